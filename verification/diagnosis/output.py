"""A diagnosis as JSON, as a terminal summary, and as an extended model configuration file."""
from __future__ import annotations

import math
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml

from thsa_verify.model import units
from thsa_verify.model.params import EFFECTS, PARAM_DIR

from thsa_verify.verification.diagnosis.calibration import CAL
from thsa_verify.verification.diagnosis.pipeline import Diagnosis
from thsa_verify.verification.diagnosis.replay import LOAD_FILTER_ORDER


def _clean(x):
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return round(v, 8) if math.isfinite(v) else None
    return x


def _check(v) -> dict | None:
    if v is None:
        return None
    return {"delta_bic": v.delta_bic, "null_threshold": v.null_threshold, "cv_gain": v.cv_gain, "accepted": v.accepted,
            "parameters": v.parameters, "failed": v.failed_tests(),
            "noise": "AR model of the final residual, slow part included"}


def cause_record(v) -> dict:
    return {
        "effect": v.candidate.id,
        "parameters": v.parameters,
        "intervals": v.intervals,
        "values": ("final: the extended model's values after the final re-test (step 3)" if v.interval_parts.get("method")
                   else f"screening fit at step {v.step}, not in the final model (ambiguous with "
                        f"{', '.join(v.ambiguous_with) or 'a member'}); intervals from the block sandwich of its Jacobian"),
        "interval_method": v.interval_parts.get("method"),
        "interval_parts": {k: x for k, x in v.interval_parts.items() if k != "method"},
        "evidence": {
            "physics": v.candidate.physics,
            "step": v.step,
            "rescue": v.rescue,
            "delta_bic": v.delta_bic,
            "null_threshold": v.null_threshold,
            "cv_gain": v.cv_gain,
            "cv_method": v.cv_method,
            "cv_linearised": v.cv_linear,
            "dispersion": v.dispersion,
            "signature": v.signature,
            "away_from_bounds": v.away_from_bounds,
            "interval_excludes_no_effect": v.excludes_no_effect,
            "ambiguous_with": list(v.ambiguous_with),
            "kind": "physical effect",
            "confirmation": _check(v.confirmation),
        },
    }


def _with(v) -> list[str]:
    return [e for e in v.fit[0].assignment if e not in (v.candidate.id, CAL)] if v.step > 1 else []


def as_json(d: Diagnosis) -> dict:
    dropped = [{"effect": v.candidate.id, "step": v.step, "why": v.dropped_because}
               for v in d.verdicts if v.dropped_because]
    out = {
        "headline": d.verdict["headline"],
        "unexplained": d.verdict["unexplained"],
        "calibration_at_bounds": d.verdict.get("calibration_at_bounds", []),
        "causes": [cause_record(v) for v in d.causes],
        "dropped": dropped,
        "calibration": d.cal_table,
        "replay": {"load_bandwidth_hz": d.load_bw,
                   "load_filter": f"Butterworth order {LOAD_FILTER_ORDER}, zero phase" if d.load_bw is not None else "none"},
        "candidates": [{"effect": v.candidate.id, "delta_bic": v.delta_bic, "null_threshold": v.null_threshold,
                        "cv_gain": v.cv_gain, "cv_method": v.cv_method, "accepted": v.accepted, "suspect": v.suspect, "step": v.step,
                        "rescue": v.rescue,
                        "with": _with(v), "parameters": v.parameters, "dispersion": v.dispersion,
                        "gain_by_window": v.signature.get("gain_by_window", {}),
                        "gain_outside_expected": v.signature.get("gain_outside_expected"),
                        "expected_windows": list(v.candidate.signature),
                        "failed": v.failed_tests()} for v in d.verdicts],
        "gain": {k: {kk: vv for kk, vv in g.items()} for k, g in d.gain.items()},
    }
    return _clean(out)


def _fmt(v, nd=4) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x, nd) for x in v) + "]"
    return str(v)


def _fit_line(e: dict) -> str:
    if e.get("fit_pct") is None and e.get("agreement_pct") is not None:
        return f"agreement {_fmt(e.get('agreement_pct'))} %"
    if e.get("fit_flag"):
        return f"fit % not meaningful ({e['fit_flag']})   RMSE {_fmt(e['rmse'])}"
    return f"fit {e['fit_pct']:7.2f} %   NRMSE {e['nrmse']:.4f}   max error {e['max_error']:.4g} at {_fmt(e['t_max_error_s'])} s"


def summary(d: Diagnosis, data_path: str) -> str:
    L = []
    g = d.gain
    L.append(f"diagnosis of {data_path}  [{d.measured.duration_s:g} s at {1.0 / d.measured.dt:g} Hz, "
             f"base model '{d.base.name}']")
    L.append(d.verdict["headline"])
    nz = d.discrepancy["noise"]
    L.append("  noise: " + ", ".join(f"{ch} {v['marginal_sigma']:.3g}" + (f" (AR({len(v['ar'])}))" if v["ar"] else " (white)")
                                     for ch, v in nz.items()))
    L.append(f"  replay: the recorded load low-passed at {d.load_bw:g} Hz (order {LOAD_FILTER_ORDER} Butterworth, zero "
             f"phase: the load cell's noise is not a force the rig applied)" if d.load_bw is not None
             else "  replay: the recorded load as it is (--load-bandwidth 0)")
    L.append("discrepancy of the file's model:")
    for ch, e in g["baseline"]["channels"].items():
        L.append(f"  {ch:<22} {_fit_line(e)}")
    L.append(f"calibration (declared in {d.calibration.source}; value [95 % interval: the local block sandwich, each "
             f"end moved out by the model-form allowance] vs the file's value):")
    for r in d.cal_table:
        flag = "  AT BOUND" if r.get("at_bound") else ""
        iv = f" [{_fmt(r['interval'][0])}, {_fmt(r['interval'][1])}]" if r.get("interval") else ""
        if r.get("interval") and r.get("allowance"):
            iv += f" (model form +-{_fmt(r['allowance'])})"
        L.append(f"  {r['key']:<24} {_fmt(r['value'])}{iv} {r['unit']}   file {_fmt(r['file_value'])}{flag}"
                 + (f"  ({r['note']})" if r.get("note") else ""))
    L.append("candidates, each fitted jointly with the calibration (step 1 alone, 2 paired with the best, "
             "3 final re-test; r: a rescue's second selection (near misses, collapsed candidates)); misfit-scaled "
             "BIC gain vs null threshold, cv gain, gain share in its own windows:")
    for v in d.verdicts:
        verdict = "ACCEPTED" if v.accepted else ("SUSPECT: " if v.suspect else "rejected: ") + "; ".join(v.failed_tests()[:2])
        own = v.signature.get("share_in_expected", 0.0)
        if v.accepted and not v.signature.get("localisable", True):
            verdict += f" (not localised: its windows cover {v.signature['time_share']:.0%} of the record)"
        L.append(f"  {v.step}{'r' if v.rescue else ' '}{v.candidate.id:<24} {v.delta_bic:10.1f} vs {v.null_threshold:7.1f}  "
                 f"cv {v.cv_gain:+.3f}  own windows {own:4.0%}  {verdict}")
    if d.causes:
        L.append("named causes (final values: the extended model after the step-3 re-test; 95 % profile-likelihood "
                 "intervals widened by the model-form allowance):")
        for v in d.causes:
            pars = ", ".join(f"{k} = {_fmt(val)} [{_fmt(v.intervals[k][0])}, {_fmt(v.intervals[k][1])}]"
                             for k, val in v.parameters.items())
            amb = f"  AMBIGUOUS with {', '.join(v.ambiguous_with)}" if v.ambiguous_with else ""
            if not v.interval_parts.get("method"):
                amb += f" (screening fit at step {v.step}, not in the final model; Jacobian-sandwich interval)"
            L.append(f"  {v.candidate.id}: {pars}{amb}")
            for k in v.parameters:
                part = v.interval_parts.get(k)
                if part:
                    L.append(f"    {k}: profile [{_fmt(part['profile'][0])}, {_fmt(part['profile'][1])}], model-form "
                             f"allowance +-{_fmt(part['allowance'])}")
            L.append(f"    {v.candidate.physics}")
    for v in d.verdicts:
        if v.dropped_because:
            L.append(f"  {v.candidate.id} (accepted at step {v.step}) {v.dropped_because}")
    L.append("gain (file model -> calibrated -> extended):")
    for ch in g["baseline"]["channels"]:
        b, c, x = (g[k]["channels"][ch] for k in ("baseline", "calibrated", "extended"))
        what = "fit_pct" if b.get("fit_pct") is not None or b.get("fit_flag") else "agreement_pct"
        vals = [("n/a" if e.get("fit_flag") else _fmt(e.get(what))) for e in (b, c, x)]
        L.append(f"  {ch:<22} {what.split('_')[0]:<9} {vals[0]} % -> {vals[1]} % -> {vals[2]} %")
    L.append(f"  held-out error (noise units) {g['baseline']['heldout_error']:.3f} -> {g['calibrated']['heldout_error']:.3f} "
             f"-> {g['extended']['heldout_error']:.3f}")
    keys = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_fb_l_s")
    L.append(f"  {'index':<12} {'file':>10} {'extended':>10} {'measured':>10}")
    for k in keys:
        L.append(f"  {k:<12} {_fmt(g['baseline']['indexes'].get(k)):>10} {_fmt(g['extended']['indexes'].get(k)):>10} "
                 f"{_fmt(g['measured']['indexes'].get(k)):>10}")
    t = d.timing
    L.append(f"({t['wall_s']:.1f} s: calibration {t['calibration_s']:.1f} s, candidates {t['selection_s']:.1f} s; "
             f"{t['jobs']} processes)")
    return "\n".join(L)


def _inherits(base) -> str:
    path = Path(base.path) if base.path else None
    if path is not None and path.resolve().parent == PARAM_DIR.resolve():
        return path.stem
    return str(path.resolve()) if path is not None else "baseline"


def extended_config(d: Diagnosis, data_path: str) -> dict:
    """Model configuration: the base file plus the fitted effects (same format as model/parameters)."""
    when = datetime.now(timezone.utc).strftime("%Y-%m-%d")
    params: dict[str, dict] = {}
    effects: dict[str, bool] = {}
    named = {}
    for v in d.causes:
        named.setdefault(v.candidate.id, v)
    for key, value in d.extended.values(CAL).items():
        if key.startswith(("replay.", "sensor.")):
            continue
        group, sym = key.split(".", 1)
        row = next((r for r in d.cal_table if r["key"] == key), {})
        iv = row.get("interval")
        ci = (f"; 95 % interval [{iv[0]:.4g}, {iv[1]:.4g}] (local block sandwich and model-form allowance)"
              if iv else "")
        params.setdefault(group, {})[sym] = {
            "value": float(f"{value:.6g}"), "unit": d.base.params[key].unit,
            "source": f"calibrated: {{against: {Path(data_path).name}, method: verify diagnose bounded robust multi-start fit}}{ci}",
        }
        for effect, names in EFFECTS.items():
            if any(pk == key for pk, _u in names.values()) and not d.base.effects.get(effect, False):
                effects[effect] = True  # a calibrated loss of an effect the base had off
    for effect, values in d.extended.assign.items():
        if effect not in EFFECTS:
            continue
        effects[effect] = True
        v = named.get(effect)
        for name, value in values.items():
            pkey, unit = EFFECTS[effect][name]
            group, sym = pkey.split(".", 1)
            file_unit = d.base.params[pkey].unit
            iv = v.intervals.get(name) if v is not None else None
            ci = f"; 95 % interval [{iv[0]:.4g}, {iv[1]:.4g}] {unit}" if iv else ""
            params.setdefault(group, {})[sym] = {
                "value": float(f"{units.from_si(units.to_si(value, unit), file_unit):.6g}"),
                "unit": file_unit,
                "source": f"fitted by verify diagnose from {Path(data_path).name} on {when}{ci}",
            }
    desc = ("Extended by diagnosis: " + ", ".join(effects)) if effects else \
        "Diagnosis found no significant discrepancy: identical to the base configuration"
    sens = [r for r in d.cal_table if r["group"] in ("sensor", "replay") and r.get("value") is not None]
    if sens:
        desc += "; measurement corrections (not part of the model): " + ", ".join(
            f"{r['key']} {_fmt(r['value'])} {r['unit']}" for r in sens)
    out = {"name": f"extended-{Path(data_path).stem}", "inherits": _inherits(d.base), "description": desc,
           "source_note": f"fitted by verify diagnose from {data_path} against base model '{d.base.name}'"}
    overrides = {k: p for k, p in d.base.params.items() if p.source.startswith("override")}
    for key, p in overrides.items():  # the base's own command-line overrides, kept explicit
        group, sym = key.split(".", 1)
        params.setdefault(group, {}).setdefault(sym, {"value": p.value, "unit": p.unit, "source": f"base model {p.source}"})
    base_on = {e: on for e, on in d.base.effects.items() if on}
    out["effects"] = {**base_on, **effects} if base_on or effects else {}
    out["parameters"] = params
    return out


def write_extended_config(d: Diagnosis, data_path: str, path: Path) -> None:
    data = extended_config(d, data_path)
    head = ("# Model configuration written by `verify diagnose`: the base configuration plus the effects the\n"
            "# diagnosis named, at their fitted values. Load it with `verify simulate --config FILE`.\n")
    path.write_text(head + yaml.safe_dump(data, sort_keys=False, width=120))
