"""`verify run`: run every linked case in parallel processes, evaluate, write the artifacts.

The evidence function is injectable (``evidence=run_case`` by default) so tests can run the whole
pipeline on fakes. Results do not depend on the number of jobs: cases are keyed by id, and every
list written is sorted.
"""
from __future__ import annotations

import json
import math
import os
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ProcessPoolExecutor
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Mapping

from thsa_verify.verification.evidence.coverage import compute_coverage, load_band
from thsa_verify.verification.errors import EvidenceError, InputError, SimulationDiverged
from thsa_verify.verification.evidence.evaluate import (CAMPAIGN, ERROR, EXPLORATION, FAIL, INCONCLUSIVE, JUSTIFIED, MUTATION,
                                                        NOT_APPLICABLE, NOT_RUN, CaseOutcome, Evaluation, closure, evaluate, needed_cases)
from thsa_verify.verification.model_under_test.model import NotApplicable
from thsa_verify.verification.requirements.fingerprint import case_definition_fingerprint, review_info
from thsa_verify.verification.requirements.integrity import Checked, children_of

SERIES_BUCKETS = 500
STOP_SPEED_MM_S = 0.1  # |commanded speed| below this counts as 'stop' for the load-band table
PLOT_CHANNELS = (
    "speed_cmd_mm_s", "trim_speed_mm_s", "load_force_N", "motor_current_A", "nut_position_mm",
    "motor_speed_rpm", "rvdt_speed_rpm", "speed_discrepancy_rpm", "motor_torque_Nm", "screw_torque_Nm",
    "torque_limiter_slip_deg",
    "primary_path_force_N", "secondary_path_force_N", "lvdt_secondary_mm",
    "ratchet_upper_blocked", "ratchet_lower_blocked", "brake_engaged",
)

Evidence = Callable[..., Any]
Progress = Callable[[str], None]


# ---------------------------------------------------------------- one case
def _plain(value: Any) -> Any:
    """numpy scalars and containers -> plain JSON-able Python values."""
    if hasattr(value, "item") and not isinstance(value, (list, tuple, dict)):
        try:
            value = value.item()
        except (TypeError, ValueError):
            pass
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        return value
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        items = [_plain(v) for v in value]
        return sorted(items, key=repr) if isinstance(value, (set, frozenset)) else items
    return str(value)


def decimate(t, y, buckets: int = SERIES_BUCKETS) -> tuple[list[float], list[float]]:
    """Min/max envelope per bucket so peaks survive the downsampling for the plots."""
    import numpy as np

    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = len(t)
    if n <= 2 * buckets:
        return t.tolist(), y.tolist()
    edges = np.linspace(0, n, buckets + 1).astype(int)
    idx = []
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        i, j = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        idx.extend(sorted({i, j}))
    idx = np.asarray(idx)
    return t[idx].tolist(), y[idx].tolist()


def band_fractions(t, speed_mm_s, load_N) -> dict[str, float]:
    """Fraction of run time per 'quadrant|load band' (paper sign conventions).

    The quadrant is the commanded trim direction x the load sign: what the case sets out to exercise,
    so rebounds after a jam or settling under a hold do not count as trimming."""
    import numpy as np

    t = np.asarray(t, dtype=float)
    if len(t) < 2:
        return {}
    dt = np.diff(t, append=t[-1])
    v = np.asarray(speed_mm_s, dtype=float)
    f = np.asarray(load_N, dtype=float)
    moving = np.abs(v) >= STOP_SPEED_MM_S
    total = float(dt.sum())
    out: dict[str, float] = {}
    if total <= 0:
        return out
    for up in (True, False):
        for tension in (True, False):
            mask = moving & ((v > 0) if up else (v < 0)) & ((f >= 0) if tension else (f < 0))
            q = f"{'up' if up else 'down'}-{'tension' if tension else 'compression'}"
            bands = np.array([load_band(abs(x)) for x in f[mask]]) if mask.any() else np.array([])
            for band in sorted(set(bands.tolist())):
                frac = float(dt[mask][bands == band].sum()) / total
                if frac > 0:
                    out[f"{q}|{band}"] = frac
    return out


def outcome_from_run(case, run) -> CaseOutcome:
    """Light, picklable summary of a CaseRun: metrics, coverage facts and decimated plot series."""
    series, bands = None, {}
    result = getattr(run, "result", None)
    if result is not None:
        chans = getattr(result, "channels", {}) or {}
        series = {name: decimate(result.t, chans[name]) for name in PLOT_CHANNELS if name in chans}
        if "speed_cmd_mm_s" in chans and "trim_speed_mm_s" in chans:  # what E_vmax is taken of, for its plot
            import numpy as np

            series["tracking_error_mm_s"] = decimate(result.t, np.asarray(chans["speed_cmd_mm_s"]) - np.asarray(chans["trim_speed_mm_s"]))
        speed = chans.get("speed_cmd_mm_s", chans.get("trim_speed_mm_s"))
        if speed is not None and "load_force_N" in chans:
            bands = band_fractions(result.t, speed, chans["load_force_N"])
    return CaseOutcome(
        case_id=case.id, status="ran", metrics=_plain(dict(getattr(run, "metrics", {}) or {})),
        wall_s=float(getattr(run, "wall_s", 0.0) or 0.0), fingerprint=str(getattr(run, "fingerprint", "") or ""),
        config_name=str(getattr(run, "config_name", "") or ""),
        quadrants=_plain(dict(getattr(run, "quadrants", {}) or {})),
        noback_modes=sorted([list(m) for m in (getattr(run, "noback_modes", None) or set())]),
        faults=_plain(list(getattr(run, "faults", []) or [])), bands=bands, series=series,
        details=_plain(dict(getattr(run, "details", {}) or {})),
        not_applicable=_plain(dict(getattr(run, "not_applicable", {}) or {})),
        stl=_plain(dict(getattr(run, "stl", None) or {})))


def run_one(evidence: Evidence, case) -> CaseOutcome:
    """Run one case; an evidence that cannot be produced yet is 'not-run', a diverged run an 'error'."""
    start = time.perf_counter()
    try:
        run = evidence(case)
    except NotImplementedError as exc:
        return CaseOutcome(case.id, "not-run", f"evidence not available: {exc}", wall_s=time.perf_counter() - start)
    except NotApplicable as exc:
        return CaseOutcome(case.id, NOT_APPLICABLE, str(exc), wall_s=time.perf_counter() - start)
    except SimulationDiverged as exc:
        return CaseOutcome(case.id, "error", f"simulation diverged: {exc}", wall_s=time.perf_counter() - start)
    except EvidenceError as exc:
        return CaseOutcome(case.id, "error", str(exc), wall_s=time.perf_counter() - start)
    oc = outcome_from_run(case, run)
    oc.wall_s = time.perf_counter() - start  # the whole evidence call: simulation, metrics, summary
    return oc


def default_evidence(config: str | None = None) -> Evidence:
    """``run_case``; with ``config`` (a configuration name or file, ``verify run --config``) every case runs
    on that model instead of its own ``config`` (its ``sets`` and ``withs`` still apply)."""
    from thsa_verify.verification.evidence.case_run import run_case  # the only door to the model

    if config is None:
        return run_case
    import functools

    return functools.partial(run_case, config=config)


def prepare_simulator(progress: Progress | None = None) -> float:
    """Compile the simulator (first run) or load it from numba's cache, saying so with an estimate,
    before any case is timed; returns the seconds it took."""
    from thsa_verify.verification.evidence.case_run import COMPILE_ESTIMATE_S, simulator_cached, warm_up

    cached = simulator_cached()
    if progress:
        progress("loading the compiled simulator ..." if cached else
                 f"compiling the simulator (first run only, about {COMPILE_ESTIMATE_S[0]}-{COMPILE_ESTIMATE_S[1]} s; "
                 "cached on disk afterwards) ...")
    took = warm_up()
    if progress:
        progress(f"simulator {'loaded' if cached else 'compiled'} in {took:.1f} s (not counted in any case's run time)")
    return took


def _warm_worker() -> None:
    """Pool initializer: each worker process loads the cached kernel before its first case is timed."""
    from thsa_verify.verification.evidence.case_run import warm_up

    warm_up()


def run_cases(cases: list, evidence: Evidence | None = None, jobs: int | None = None,
              progress: Progress | None = None) -> dict[str, CaseOutcome]:
    default = evidence is None
    evidence = evidence or default_evidence()
    jobs = max(1, jobs or os.cpu_count() or 1)
    total = len(cases)
    out: dict[str, CaseOutcome] = {}
    if default and total:
        prepare_simulator(progress)

    def note(oc: CaseOutcome) -> None:
        out[oc.case_id] = oc
        if progress:
            extra = f" ({oc.reason})" if oc.status != "ran" else ""
            progress(f"[{len(out)}/{total}] {oc.case_id}: {oc.status} in {oc.wall_s:.2f} s{extra}")

    if jobs == 1 or total <= 1:
        for case in cases:
            note(run_one(evidence, case))
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, total), initializer=_warm_worker if default else None) as pool:
            futures = {pool.submit(run_one, evidence, case): case.id for case in cases}
            from concurrent.futures import as_completed

            for fut in as_completed(futures):
                note(fut.result())
    return dict(sorted(out.items()))


# ---------------------------------------------------------------- results.json
def model_identity() -> dict:
    """The model the evidence came from (verification/model_under_test): native kernel, or an FMU's GUID, tool, hash."""
    from thsa_verify.verification.model_under_test.model import current

    return current().identity()


def _num(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _finite(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    return _num(obj)


def _review(req) -> dict | None:
    """Reviewer, date and, for an item changed since its review, the diff against the reviewed content."""
    try:
        return _finite(_plain(review_info(req)))
    except (OSError, ValueError, TypeError, AttributeError):
        return None


def _plot_context(case) -> dict:
    """What the criterion plots need of a case beyond its metrics: the tracking amplitude and the hold window."""
    raw = getattr(case, "raw", None) or {}
    amp = None
    if getattr(case, "kind", "") == "simulation":
        try:
            amp = float(case.amplitude_mm_s)
        except (KeyError, TypeError, ValueError, AttributeError):
            amp = None
    return {"amplitude_mm_s": amp, "hold_window_s": _plain(raw.get("hold_window_s"))}


def results_dict(ev: Evaluation, checked: Checked, generated_at: str | None = None,
                 coverage: Mapping | None = None) -> dict:
    kids = children_of(checked.requirements)
    case_status: dict[str, list[str]] = {}
    for v in ev.requirements:
        for c in v.criteria:
            case_status.setdefault(c.case, []).append(c.status)
    reqs = []
    for v in ev.requirements:
        r = v.requirement
        cells = []
        extra = ({EXPLORATION} if v.exploration is not None else set()) | {f"{CAMPAIGN}{c['campaign']}" for c in v.campaigns}
        extra |= {c.case for c in v.criteria if c.case == MUTATION}
        for cid in sorted(set(r.verified_by) | extra):
            cell = v.cell(cid)
            cells.append({"id": cid, "status": cell[0] if cell else NOT_RUN, "margin": _num(cell[1]) if cell else None})
        reqs.append({
            "id": r.id, "title": r.title, "text": r.text, "rationale": r.rationale, "type": r.type, "level": r.level,
            "method": r.method, "source": r.source, "parents": sorted(r.parents), "children": sorted(kids.get(r.id, [])),
            "status": v.status, "evidence_status": v.evidence_status, "suspect": v.suspect,
            "suspect_reasons": v.suspect_reasons, "margin": _num(v.margin), "reason": v.reason,
            "justification": None if r.justification is None else {
                "reason": r.justification.reason, "approved_by": r.justification.approved_by, "reference": r.justification.reference},
            "fingerprint": v.stamp, "file": Path(r.path).name, "review": _review(r),
            "criteria": [{
                "metric": c.criterion.metric, "op": c.criterion.op, "threshold": c.criterion.threshold, "unit": c.criterion.unit,
                "value": _finite(c.value), "margin": _num(c.margin), "normalised_margin": _num(c.normalised),
                "case": c.case, "status": c.status, "reason": c.reason, "fingerprint": c.fingerprint,
                **({"stl": _finite(c.stl)} if c.stl is not None else {}),
            } for c in v.criteria],
            "cases": cells,
            "exploration": _finite(v.exploration) if v.exploration is not None else None,
            "campaigns": [_finite(c) for c in v.campaigns],
            "scope_decisions": [dict(d) for d in getattr(r, "scope_decisions", ())],
            "depends_on": sorted(getattr(r, "depends_on", ())),
            "mutation_justification": getattr(r, "mutation_justification", None),
            "model_evidence": getattr(r, "model_evidence", None),
        })
    cases = []
    for cid, oc in ev.outcomes.items():
        case = checked.cases.get(cid)
        sts = case_status.get(cid, [])
        status = oc.status if oc.status != "ran" else (FAIL if FAIL in sts else ERROR if ERROR in sts
                                                       else NOT_RUN if NOT_RUN in sts or not sts
                                                       else NOT_APPLICABLE if NOT_APPLICABLE in sts else "pass")
        cases.append({
            "id": cid, "title": getattr(case, "title", cid), "kind": getattr(case, "kind", ""),
            "status": status, "reason": oc.reason, "wall_s": round(oc.wall_s, 4),
            "indexes": _finite(dict(sorted(oc.metrics.items()))), "config": oc.config_name,
            "fingerprint": oc.fingerprint,
            "definition_fingerprint": case_definition_fingerprint(getattr(case, "raw", {}) or {}) if case is not None else "",
            "verifies": sorted(getattr(case, "verifies", ()) or ()),
            "quadrants": _finite(dict(sorted(oc.quadrants.items()))), "noback_modes": oc.noback_modes,
            "faults": _finite(oc.faults), "load_bands": _finite(dict(sorted(oc.bands.items()))),
            "details": _finite(oc.details),
            **_plot_context(case),
        })
    summary = ev.summary()
    summary["exit_status"] = ev.exit_status()
    summary["wall_s"] = round(sum(oc.wall_s for oc in ev.outcomes.values()), 4)
    out = {"schema": "thsa-verify-results/1", "generated_at": generated_at, "summary": summary,
           "requirements": reqs, "cases": cases, "model_under_test": _finite(model_identity())}
    if coverage is not None:
        out["coverage"] = _finite(coverage)
    if getattr(ev, "mutation", None) is not None:
        out["mutation"] = _finite(ev.mutation)
    try:
        from thsa_verify.verification.evidence.credibility import credibility

        out["credibility"] = _finite(credibility())
    except Exception as exc:  # the report still renders; it says why the section is empty
        out["credibility"] = {"error": f"{type(exc).__name__}: {exc}", "calibrated": [], "cross": None,
                              "suspect": True, "suspect_reasons": [f"credibility: could not be read ({exc})"]}
    if out["credibility"].get("suspect"):  # a stale cross table is suspect evidence too (trust review finding 5)
        summary["suspect"] += 1
        summary["suspect_reasons"] = list(out["credibility"].get("suspect_reasons") or [])
    return out


def dumps(results: Mapping) -> str:
    return json.dumps(results, indent=2, sort_keys=True, allow_nan=False) + "\n"


# ---------------------------------------------------------------- junit.xml
def _show(x: Any) -> str:
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, str):
        return repr(x)
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def junit_xml(results: Mapping) -> str:
    """One testcase per requirement x case; fail -> <failure>, error -> <error>, not-run, inconclusive
    or justified -> <skipped>."""
    walls = {c["id"]: c.get("wall_s") or 0.0 for c in results.get("cases", [])}
    root = ET.Element("testsuites", name="thsa-verify")
    totals = {"tests": 0, "failures": 0, "skipped": 0, "errors": 0}
    for r in results["requirements"]:
        if not r["cases"]:
            continue  # a pure parent: its verdict is the roll-up of its children's testcases
        suite = ET.SubElement(root, "testsuite", name=r["id"])
        props = ET.SubElement(suite, "properties")
        ET.SubElement(props, "property", name="status", value=r["status"])
        ET.SubElement(props, "property", name="margin", value=_show(r["margin"]))
        ET.SubElement(props, "property", name="suspect", value=_show(r["suspect"]))
        if r["suspect"]:
            ET.SubElement(props, "property", name="suspect_reasons", value="; ".join(r["suspect_reasons"]))
        counts = {"tests": 0, "failures": 0, "skipped": 0, "errors": 0}
        for cell in r["cases"]:
            cid = cell["id"]
            tc = ET.SubElement(suite, "testcase", classname=r["id"], name=cid, time=f"{walls.get(cid, 0.0):.3f}")
            crit = [c for c in r["criteria"] if c["case"] == cid]
            lines = [f"{c['metric']} {c['op']} {_show(c['threshold'])} {c['unit']}".rstrip()
                     + f": value {_show(c['value'])}, margin {_show(c['margin'])} -> {c['status']}" for c in crit]
            counts["tests"] += 1
            if cell["status"] == FAIL and r["status"] != JUSTIFIED:
                counts["failures"] += 1
                msg = "; ".join(c["reason"] for c in crit if c["status"] == FAIL) or "failed"
                ET.SubElement(tc, "failure", message=msg, type="requirement").text = "\n".join(lines)
                continue
            if cell["status"] == ERROR and r["status"] != JUSTIFIED:
                counts["errors"] += 1
                msg = "; ".join(c["reason"] for c in crit if c["status"] == ERROR) or "evidence error"
                ET.SubElement(tc, "error", message=msg, type="evidence").text = "\n".join(lines)
                continue
            if cell["status"] in (NOT_RUN, INCONCLUSIVE, JUSTIFIED, NOT_APPLICABLE) or (r["status"] == JUSTIFIED and cell["status"] != "pass"):
                counts["skipped"] += 1
                why = r["reason"] if r["status"] == JUSTIFIED else \
                    "; ".join(c["reason"] for c in crit if c["status"] in (NOT_RUN, INCONCLUSIVE, JUSTIFIED, NOT_APPLICABLE)) or "not run"
                ET.SubElement(tc, "skipped", message=why)
            if lines:
                ET.SubElement(tc, "system-out").text = "\n".join(lines)
        for k, n in counts.items():
            suite.set(k, str(n))
            totals[k] += n
    for k, n in totals.items():
        root.set(k, str(n))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


# ---------------------------------------------------------------- the whole run
def run_requirements(checked: Checked, *, evidence: Evidence | None = None, jobs: int | None = None,
                     only: list[str] | None = None, progress: Progress | None = None,
                     explore: Callable[[list, Mapping], Mapping[str, Mapping]] | None = None,
                     campaigns: Callable[[list, Mapping], Mapping[str, list]] | None = None,
                     mutation: Callable[[list, Mapping], Mapping[str, Mapping]] | None = None,
                     config: str | None = None) -> Evaluation:
    """Run the cases linked to the selected requirements and evaluate them (on ``config`` if given).

    ``explore``, when given, is called with the selected requirements and the cases and returns
    ``{requirement id: {"falsified", "worst_margin", "counterexample", ...}}`` (issue 5's hook).
    ``campaigns``, likewise, returns ``{requirement id: [statistical verdict, ...]}`` (issue 7's
    ``cli_campaign.run_hook``). ``mutation`` is called with the selected requirement ids and the case
    outcomes of the shipped model and returns verify mutate's per-requirement rows (issue 11).
    """
    kids = children_of(checked.requirements)
    selected = closure(set(only), kids) if only else {r.id for r in checked.requirements}
    ids = needed_cases(checked, selected)
    if evidence is None and config is not None:
        evidence = default_evidence(config)
    from thsa_verify.verification.stl.hooks import with_monitors  # STL criteria are monitored in the workers

    evidence = with_monitors(evidence or default_evidence(), checked)
    outcomes = run_cases([checked.cases[c] for c in ids], evidence=evidence, jobs=jobs, progress=progress)
    exploration = None
    if explore is not None:
        exploration = explore([r for r in checked.requirements if r.id in selected], checked.cases)
    statistical = None
    if campaigns is not None:
        statistical = campaigns([r for r in checked.requirements if r.id in selected], checked.cases)
    mutated = None
    if mutation is not None:
        mutated = mutation(sorted(selected), outcomes)
    ev = evaluate(checked, outcomes, set(only) if only else None, exploration, statistical,
                  None if mutated is None else mutated["requirements"])
    ev.mutation = mutated
    return ev


def ensure_writable(out: Path) -> Path:
    """Create the output directory, or fail with one clear line before any case runs."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InputError(f"cannot write the reports there: {exc.strerror or exc}", path=str(out), field="--out") from None
    return out


def write_artifacts(out: Path, ev: Evaluation, checked: Checked, *, generated_at: str | None = None) -> dict:
    """Write results.json, junit.xml, traceability.html and coverage.html to ``out``."""
    from thsa_verify.reports.render import write_reports  # rendering lives in reports/, called from this layer only

    out = ensure_writable(out)
    generated_at = generated_at or datetime.now(timezone.utc).replace(microsecond=0).isoformat()
    coverage = compute_coverage(ev, checked)
    results = results_dict(ev, checked, generated_at, coverage)
    (out / "results.json").write_text(dumps(results), encoding="utf-8")
    (out / "junit.xml").write_text(junit_xml(results), encoding="utf-8")
    write_reports(out, results, {cid: oc.series for cid, oc in ev.outcomes.items() if oc.series})
    return results
