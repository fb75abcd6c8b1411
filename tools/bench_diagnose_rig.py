"""Diagnosis on drawn test-rig records: hit rate, false discoveries, interval coverage, wall time (issue 10).

    python tools/bench_diagnose_rig.py                  # 30 effect records (5 per effect) + 20 nulls, 25 s at 1 kHz
    python tools/bench_diagnose_rig.py --records 12     # a subset: the first 12 of the interleaved order
    python tools/bench_diagnose_rig.py --jobs 2 --duration 25 --seed 100
    python tools/bench_diagnose_rig.py --rig lumped --per-effect 3 --nulls 6   # the independently written rig

Each record comes from tests/rig/drawn.py: our kernel with calibration quantities drawn from their
ranges (efficiency, loop tuning, damping, viscous loss, input delays, sensor gains and offsets), the
solver's own step and other contact regularisation, coloured noise and a slow drift, one hidden
effect at a drawn value (or none). The diagnosis gets only the CSV, against `baseline`.

- hit: the hidden effect is the first physical cause named and its parameter(s) within 35 %
  (for noback_stribeck, mu_s; omega_st is poorly identified and is not scored);
- false physical discovery: a null record on which any physical effect is named;
- coverage: share of the hidden parameters (of records where the effect is named) whose 95 % interval
  contains the true value, printed with the median relative half-width of those intervals
  ((hi - lo) / 2 / |estimate|), so that coverage bought by widening shows;
- wall time per record (the diagnosis only, not the rig simulation);
- (not a target) how often each calibration interval holds the drawn rig's own value, and how many records
  end with a calibration at the edge of its declared range (the headline's caveat); --show-calibration
  prints, per record, each entry's rig value, fitted value, interval, sandwich-only interval and allowance.
With --rig lumped the records come from tests/rig/lumped.py instead: a rig written from the paper without
the project's model (one rigid body, ideal current source, quasi-static load path, scipy's RK45), its
efficiency, loop tuning, viscous loss, delays, sensors and noise drawn too (rig.lumped.draw_lumped); it can
hide the pawl clearance, the screw-nut friction and the motor viscous loss.
Targets: hit >= 90 %, <= 1 false discovery in 20 nulls, coverage >= 85 %, <= 180 s per 25 s record (the
exit status is 0 only when all four hold).
Development seeds: the diagnosis' rules were changed after records of seeds 100, 300 and 1000 (the near-miss
refinement after seed 1000's record 22, the screw-nut friction's slow-motion window after its record 24), 9700
(the model-form allowance's step and delay variants), 9800 and 9900 (the load replayed low-passed, after 9900's
null records 8 and 9; the final re-test's joint start, after 9800's records 12, 22, 32 and 42), 10000 (measured
with the load low-passed before the mesh damping was calibrated, after the lumped rig's clearance record, not a
drawn one), 10100 (the mesh damping's range and the collapsed candidates' rescue, after its records 2 and 3),
10300 (a collapsed candidate's rescue stopped when its restart collapses again, after its null record 8),
10400 (a rescue's refinement without the calibration's restarts, after its record 3), 10500 (no refinement
restarts the calibration, after its records 1-6 and its Stribeck records), 10600 (measured on first, 50 records;
then its load-path records judged a start read off the backlash's signature, not kept); quote the figures of a
seed that was not among them.
Records are diagnosed one after another, each with --jobs processes. The machine is shared: wall
times measured while others work are pessimistic; the load average is printed.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from rig.drawn import HIDDEN_RANGES, draw_rig, record, rig_config  # noqa: E402
from rig.lumped import LUMPED_HIDDEN, draw_lumped  # noqa: E402
from rig.lumped import record as lumped_record  # noqa: E402

from thsa_verify.model.params import resolve  # noqa: E402
from thsa_verify.verification.diagnosis.data import read_measured  # noqa: E402
from thsa_verify.verification.diagnosis.excitation import excitation_case  # noqa: E402
from thsa_verify.verification.diagnosis.pipeline import NOISE_LEVEL_LIMIT, diagnose  # noqa: E402
from thsa_verify.verification.diagnosis.replay import DEFAULT_LOAD_BANDWIDTH_HZ  # noqa: E402

EFFECTS = list(HIDDEN_RANGES)
SCORED = {"noback_stribeck": ("mu_s_m",)}
TOL = 0.35
TARGETS = {"hit": 0.90, "false": 1, "coverage": 0.85, "wall": 180.0}


def calibration_truth(d) -> dict[str, tuple[float, str]]:
    """What the drawn rig set for each calibration entry the diagnosis fits (tests/rig/drawn.py), with its unit:
    the model parameters it draws (file units), its viscous loss (unless a hidden viscous loss replaced it),
    delays (s) and sensor scaling; the offset with the record mean of the slow drift the rig adds, which a
    record-long offset takes up (the calibration's drift terms have zero mean). The rig's other drawn
    quantities, the contact regularisations, have no calibration entry."""
    cfg = rig_config(d)
    out = {k: (float(v), cfg.params[k].unit) for k, v in d.sets.items()
           if k in ("gearbox.eta", "control.omega_c", "control.pm_target", "load_path.d_ds", "gearbox.d_g")}
    if not (d.hidden and d.hidden[0] == "motor_viscous_friction"):
        out["motor.f_v"] = (float(d.notes["f_v"]), cfg.params["motor.f_v"].unit)
    out.update({f"replay.{k}": (float(v), "s") for k, v in d.delays.items()})
    for short, ch, unit in (("current", "motor_current_A", "A"), ("speed", "trim_speed_mm_s", "mm/s")):
        g, o = d.sensor[ch]
        out[f"sensor.{short}_gain"] = (float(g), "-")
        out[f"sensor.{short}_offset"] = (float(o) + d.notes.get("drift_mean", {}).get(ch, 0.0), unit)
    return out


def calibration_coverage(table: list[dict], truth: dict[str, tuple[float, str]],
                         which: str = "interval") -> dict[str, bool]:
    """{key: the 95 % interval contains the rig's value} for the rows with an interval and a known value in the
    row's unit (a unit that differs is not compared). ``which``: "interval" (the reported one, with the
    model-form allowance) or "interval_local" (the block sandwich alone)."""
    out = {}
    for row in table:
        k = row["key"]
        if k in truth and row.get(which) is not None and truth[k][1] == row["unit"]:
            lo, hi = row[which]
            out[k] = bool(lo <= truth[k][0] <= hi)
    return out


def plan(per_effect: int, nulls: int, effects_of_rig: list[str] | None = None) -> list[str | None]:
    """Interleaved: every effect once, then a null, ... so a prefix (--records N) is balanced."""
    kinds = effects_of_rig or EFFECTS
    effects = [e for _ in range(per_effect) for e in kinds]
    out: list[str | None] = []
    ni = 0
    for k, e in enumerate(effects):
        out.append(e)
        if (k + 1) % len(kinds) == 0:
            for _ in range(max(1, nulls // max(per_effect, 1))):
                if ni < nulls:
                    out.append(None)
                    ni += 1
    out.extend([None] * (nulls - ni))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=None, help="run only the first N records of the plan")
    ap.add_argument("--only", default=None, metavar="K,...",
                    help="run only these records of the plan (numbered from 1 as printed; each is drawn as in the full run)")
    ap.add_argument("--per-effect", type=int, default=5)
    ap.add_argument("--nulls", type=int, default=20)
    ap.add_argument("--duration", type=float, default=25.0)
    ap.add_argument("--jobs", type=int, default=2, help="processes per diagnosis")
    ap.add_argument("--load-bandwidth", type=float, default=None, metavar="HZ",
                    help="replay the recorded load low-passed at HZ (verify diagnose --load-bandwidth; default the "
                         "diagnosis' own, 10 Hz); 0: as recorded")
    ap.add_argument("--seed", type=int, default=100)
    ap.add_argument("--show-calibration", action="store_true",
                    help="print, per drawn record, each calibration entry: rig value, fitted value, interval, allowance; and the "
                         "hidden effect's profile interval and the parts of its model-form allowance")
    ap.add_argument("--rig", choices=("drawn", "lumped"), default="drawn",
                    help="drawn: our kernel with drawn calibration quantities (tests/rig/drawn.py); lumped: the "
                         "independently written rig (tests/rig/lumped.py)")
    args = ap.parse_args(argv)
    todo = plan(args.per_effect, args.nulls, list(LUMPED_HIDDEN) if args.rig == "lumped" else None)
    if args.records is not None:
        todo = todo[:args.records]
    hits = n_eff = false = n_null = covered = n_cov = rescues = null_rescues = n_restarts = n_stopped = null_restarts = 0
    walls, widths, held_null = [], [], []
    cal_cov: dict[str, list[bool]] = {}
    cal_cov_local: dict[str, list[bool]] = {}
    at_edge: dict[str, int] = {}
    n_edge = 0
    print(f"{len(todo)} {args.rig} rig records of {args.duration:g} s at 1 kHz; {args.jobs} processes per diagnosis; "
          f"load average {os.getloadavg()[0]:.1f}", flush=True)
    only = {int(k) - 1 for k in args.only.split(",")} if args.only else None
    for i, hidden in enumerate(todo):
        if only is not None and i not in only:
            continue
        rng = np.random.default_rng(args.seed + i)
        case = excitation_case(int(rng.integers(1_000_000)), args.duration)
        with tempfile.TemporaryDirectory() as tmp:
            if args.rig == "lumped":
                rig, rec, drawn_hidden = draw_lumped(rng, hidden)
                m = read_measured(lumped_record(case, rec, rig, rng, Path(tmp) / "rig.csv"))
            else:
                d = draw_rig(rng, hidden)
                drawn_hidden = d.hidden
                m = read_measured(record(case, d, rng, Path(tmp) / "rig.csv"))
        t0 = time.perf_counter()
        bw = DEFAULT_LOAD_BANDWIDTH_HZ if args.load_bandwidth is None else (args.load_bandwidth or None)
        dg = diagnose(m, resolve("baseline"), seed=i, jobs=args.jobs, load_bw=bw)
        wall = time.perf_counter() - t0
        walls.append(wall)
        edge = [e["key"] for e in dg.verdict.get("calibration_at_bounds", [])]
        n_edge += bool(edge)
        for k in edge:
            at_edge[k] = at_edge.get(k, 0) + 1
        if args.rig == "drawn":
            for k, ok in calibration_coverage(dg.cal_table, calibration_truth(d)).items():
                cal_cov.setdefault(k, []).append(ok)
            for k, ok in calibration_coverage(dg.cal_table, calibration_truth(d), "interval_local").items():
                cal_cov_local.setdefault(k, []).append(ok)
            if args.show_calibration:
                truth = calibration_truth(d)
                for row in dg.cal_table:
                    if row["key"] in truth and row.get("interval") is not None:
                        print(f"      {row['key']:24s} rig {truth[row['key']][0]:.5g}  fitted {row['value']:.5g}  "
                              f"interval [{row['interval'][0]:.5g}, {row['interval'][1]:.5g}]  "
                              f"local [{row['interval_local'][0]:.5g}, {row['interval_local'][1]:.5g}]  "
                              f"allowance {row.get('allowance', float('nan')):.3g} {row['unit']}", flush=True)
        named = [v for v in dg.causes]
        rescued = dg.timing["rescues_refined"]   # rescues refined and selected again (pipeline.rescues: near misses, collapsed)
        restarts = dg.timing["collapsed_restarts"]   # collapsed candidates restarted in their own range (grid_profile)
        stopped = dg.timing["collapsed_stopped"]     # ... of which the restart collapsed again: not refined
        rescues += rescued
        null_rescues += rescued if hidden is None else 0
        n_restarts += restarts
        n_stopped += stopped
        null_restarts += restarts if hidden is None else 0
        if hidden is None:
            n_null += 1
            false += bool(named)
            held_null.append(dg.gain["extended"]["heldout_error"])
            line = (f"null: named {[v.candidate.id for v in named] or 'nothing'}; held-out error {held_null[-1]:.3f} "
                    f"noise units (unexplained above NOISE_LEVEL_LIMIT {NOISE_LEVEL_LIMIT:g})")
        else:
            n_eff += 1
            _e, values = drawn_hidden
            scored = SCORED.get(hidden, tuple(values))
            top = named[0] if named else None
            ok = top is not None and top.candidate.id == hidden and all(
                abs(top.parameters[k] - values[k]) <= TOL * abs(values[k]) for k in scored)
            hits += ok
            mine = next((v for v in named if v.candidate.id == hidden), None)
            cov = []
            if mine is not None:
                for k in scored:
                    lo, hi = mine.intervals[k]
                    cov.append(bool(lo <= values[k] <= hi))
                    widths.append(0.5 * (hi - lo) / max(abs(mine.parameters[k]), 1e-300))
                covered += sum(cov)
                n_cov += len(cov)
            got = {k: float(f"{mine.parameters[k]:.5g}") for k in scored} if mine else None
            ivs = {k: [float(f"{x:.5g}") for x in mine.intervals[k]] for k in scored} if mine else None
            line = (f"{hidden} {dict((k, values[k]) for k in scored)}: {'HIT' if ok else 'miss'}; named "
                    f"{[v.candidate.id for v in named] or 'nothing'}; fitted {got} {ivs}; covers {cov}")
        print(f"[{i + 1:2d}/{len(todo)}] {wall:6.1f} s  {line}{f'  ({rescued} rescue(s) refined)' if rescued else ''}"
              f"{f'  ({restarts} collapsed restart(s), {stopped} collapsed again)' if restarts else ''}"
              f"{f'  calibration at the edge: {edge}' if edge else ''}", flush=True)
        if args.show_calibration and hidden is not None and mine is not None:
            for k in scored:   # how the hidden effect's interval is made: the profile and the allowance's parts
                parts = mine.interval_parts.get(k, {})
                prof = parts.get("profile")
                shifts = ", ".join(f"{src} {v:.3g}" for src, v in parts.get("model_form_shifts", {}).items())
                print(f"      {k}: profile [{prof[0]:.6g}, {prof[1]:.6g}], allowance {parts.get('allowance', 0.0):.3g} "
                      f"({shifts}); rig {values[k]:.6g}" if prof else f"      {k}: no profile", flush=True)
    hit_rate = hits / n_eff if n_eff else float("nan")
    coverage = covered / n_cov if n_cov else float("nan")
    worst = max(walls) if walls else 0.0
    half = float(np.median(widths)) if widths else float("nan")
    print(f"hit rate {hits}/{n_eff} = {hit_rate:.0%} (target >= {TARGETS['hit']:.0%}); false physical discoveries "
          f"{false}/{n_null} (target <= {TARGETS['false']} in 20); coverage {covered}/{n_cov} = {coverage:.0%} "
          f"(target >= {TARGETS['coverage']:.0%}), median relative half-width {half:.1%}; wall per record mean {np.mean(walls):.1f} s, max {worst:.1f} s "
          f"(target <= {TARGETS['wall']:.0f} s for 25 s); load average {os.getloadavg()[0]:.1f}")
    print(f"rescues refined and selected again: {rescues} ({null_rescues} on nulls); collapsed candidates restarted "
          f"in their own range: {n_restarts} ({null_restarts} on nulls), {n_stopped} of them collapsed again")
    print(f"records with a calibration at the edge of its declared range: {n_edge}/{len(walls)}"
          + (" (" + ", ".join(f"{k} {v}" for k, v in sorted(at_edge.items())) + ")" if at_edge else ""))
    if cal_cov:
        # not a target: the calibration's intervals (Jacobian sandwich, sensor terms by sensor_intervals, each
        # widened by the model-form allowance) are reported next to the file's values; this says how often they
        # hold the rig's own value, and how often the sandwich alone would
        print("calibration intervals holding the rig's value: " + ", ".join(
            f"{k} {sum(v)}/{len(v)}" for k, v in sorted(cal_cov.items())))
        print("  the block sandwich alone (without the model-form allowance): " + ", ".join(
            f"{k} {sum(v)}/{len(v)}" for k, v in sorted(cal_cov_local.items())))
    if held_null:
        print(f"null records' held-out error: max {max(held_null):.3f}, median {float(np.median(held_null)):.3f} noise "
              f"units (NOISE_LEVEL_LIMIT {NOISE_LEVEL_LIMIT:g})")
    ok = ((not n_eff or hit_rate >= TARGETS["hit"]) and false <= TARGETS["false"] * max(n_null, 1) / 20
          and (not n_cov or coverage >= TARGETS["coverage"]) and worst <= TARGETS["wall"] * args.duration / 25.0)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
