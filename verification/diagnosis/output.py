"""A diagnosis as JSON, as a terminal summary, and as an extended model configuration file."""
from __future__ import annotations

import math
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml

from thsa_verify.model import units
from thsa_verify.model.params import EFFECTS, PARAM_DIR

from thsa_verify.verification.diagnosis.candidates import SENSOR
from thsa_verify.verification.diagnosis.pipeline import Diagnosis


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


def cause_record(v) -> dict:
    return {
        "effect": v.candidate.id,
        "parameters": v.parameters,
        "intervals": v.intervals,
        "evidence": {
            "physics": v.candidate.physics,
            "step": v.step,
            "delta_bic": v.delta_bic,
            "null_threshold": v.null_threshold,
            "cv_gain": v.cv_gain,
            "signature": v.signature,
            "away_from_bounds": v.away_from_bounds,
            "interval_excludes_no_effect": v.excludes_no_effect,
            "ambiguous_with": list(v.ambiguous_with),
            "kind": "sensor calibration" if v.candidate.sensor else "physical effect",
            "confirmation": None if v.confirmation is None else {
                "delta_bic": v.confirmation.delta_bic, "null_threshold": v.confirmation.null_threshold,
                "cv_gain": v.confirmation.cv_gain, "accepted": v.confirmation.accepted,
                "noise": "AR model of the final residual, slow part included"},
        },
    }


def as_json(d: Diagnosis) -> dict:
    out = {
        "causes": [cause_record(v) for v in d.causes],
        "candidates": [{"effect": v.candidate.id, "delta_bic": v.delta_bic, "null_threshold": v.null_threshold,
                        "cv_gain": v.cv_gain, "accepted": v.accepted, "step": v.step,
                        "with": [e for e in v.fit[0].assignment if e != v.candidate.id] if v.step > 1 else [],
                        "parameters": v.parameters, "failed": v.failed_tests()} for v in d.verdicts],
        "gain": d.gain,
    }
    return _clean(out)


def _fmt(v, nd=4) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def summary(d: Diagnosis, data_path: str) -> str:
    L = []
    g = d.gain
    L.append(f"diagnosis of {data_path}  [{d.measured.duration_s:g} s at {1.0 / d.measured.dt:g} Hz, "
             f"base model '{d.base.name}']")
    nz = d.discrepancy["noise"]
    L.append("  noise: " + ", ".join(f"{ch} {v['marginal_sigma']:.3g}" for ch, v in nz.items()))
    L.append("discrepancy of the base model:")
    for ch, e in g["baseline"]["channels"].items():
        if e["fit_pct"] is None:
            L.append(f"  {ch:<22} agreement {_fmt(e.get('agreement_pct'))} %")
        else:
            L.append(f"  {ch:<22} fit {e['fit_pct']:7.2f} %   NRMSE {e['nrmse']:.4f}   max error {e['max_error']:.4g}"
                     f" at {_fmt(e['t_max_error_s'])} s")
    conc = d.discrepancy["concentration"]
    L.append(f"  residual concentrates in {conc['peak_window_s'][0]:g}-{conc['peak_window_s'][1]:g} s "
             f"({conc['peak_share']:.0%} of its energy in {conc['window_s']:g} s)")
    L.append("candidates (step 1 alone, 2 paired with the best, 3 final re-test; BIC gain vs null threshold, cv gain):")
    for v in d.verdicts:
        verdict = "ACCEPTED" if v.accepted else "rejected: " + "; ".join(v.failed_tests()[:2])
        L.append(f"  {v.step} {v.candidate.id:<24} {v.delta_bic:12.1f} vs {v.null_threshold:9.1f}  "
                 f"cv {v.cv_gain:+.3f}  {verdict}")
    if not d.causes:
        L.append("result: no significant discrepancy (no candidate passes every test)")
    else:
        L.append("named causes:")
        for v in d.causes:
            pars = ", ".join(f"{k} = {_fmt(val)} [{_fmt(v.intervals[k][0])}, {_fmt(v.intervals[k][1])}]"
                             for k, val in v.parameters.items())
            amb = f"  AMBIGUOUS with {', '.join(v.ambiguous_with)}" if v.ambiguous_with else ""
            L.append(f"  {v.candidate.id}: {pars}{amb}")
            L.append(f"    {v.candidate.physics}")
    L.append("gain (baseline -> extended; measured):")
    for ch in g["baseline"]["channels"]:
        b, x = g["baseline"]["channels"][ch], g["extended"]["channels"][ch]
        what = "fit_pct" if b["fit_pct"] is not None else "agreement_pct"
        L.append(f"  {ch:<22} {what.split('_')[0]:<9} {_fmt(b.get(what))} % -> {_fmt(x.get(what))} %")
    L.append(f"  held-out error (noise units) {g['baseline']['heldout_error']:.3f} -> {g['extended']['heldout_error']:.3f} "
             f"({g['extended']['heldout_reduction_pct']:+.1f} % reduction)")
    keys = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_fb_l_s")
    L.append(f"  {'index':<12} {'baseline':>10} {'extended':>10} {'measured':>10}")
    for k in keys:
        L.append(f"  {k:<12} {_fmt(g['baseline']['indexes'].get(k)):>10} {_fmt(g['extended']['indexes'].get(k)):>10} "
                 f"{_fmt(g['measured']['indexes'].get(k)):>10}")
    t = d.timing
    L.append(f"({t['wall_s']:.1f} s, {t['jobs']} processes)")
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
    sensor = next((v for v in d.causes if v.candidate.id == SENSOR), None)
    if sensor is not None:
        desc += (f"; current-sensor calibration gain {sensor.parameters['gain']:.4f}, offset "
                 f"{sensor.parameters['offset_A']:.4f} A (a measurement correction, not part of the model)")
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
