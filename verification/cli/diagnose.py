"""`verify diagnose DATA.csv`: what the simulation gets wrong on measured data, its cause, and the gain."""
from __future__ import annotations

import argparse
import json
import math
from datetime import datetime, timezone
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help
from thsa_verify.model.params import ConfigError, load_config

from thsa_verify.verification.diagnosis.candidates import known_ids
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.evidence.evaluate import EXIT, INCONCLUSIVE, PASS

# A record whose discrepancy stays above the noise level is not a clean result: a script must tell it apart.
EXIT_EXPLAINED, EXIT_UNEXPLAINED = EXIT[PASS], EXIT[INCONCLUSIVE]


def register(sub) -> None:
    p = sub.add_parser("diagnose", help="diagnose measured test-rig data: discrepancy, physical cause, extended model",
                       description="Replay a measured test-rig record through the base model, characterise where and how "
                                   "the simulation misses the measurement, name the physical effect(s) that explain it (each "
                                   "fitted with an interval and tested against the measurement noise), and write the "
                                   "extended configuration that includes them.\n\n"
                                   "DATA.csv: optional '# key: value' metadata lines, then one header row and one row per "
                                   "sample. Required columns: time_s, speed_cmd_mm_s, load_force_N, trim_speed_mm_s, "
                                   "motor_current_A; optional: nut_position_mm, motor_speed_rpm, lvdt_secondary_mm, "
                                   "ratchet_upper_blocked, ratchet_lower_blocked. Signs: trim up positive, tensile load "
                                   "positive, motor current positive when it drives the trim downward. "
                                   "`verify simulate CASE --csv FILE` writes this format.\n\n"
                                   f"Exit status {EXIT_EXPLAINED} when the record is explained (at the noise level, by the "
                                   f"calibration or by the named causes), {EXIT_UNEXPLAINED} when a discrepancy above the "
                                   "noise level stays unexplained (the JSON's `unexplained`), 2 on bad input.",
                       epilog="examples:\n  verify simulate paper-5.1-triangular-load --csv rig.csv   a record to try it on\n"
                              "  verify diagnose rig.csv --out build/diagnosis        diagnosis.html + extended-config.yaml\n"
                              "  verify diagnose rig.csv --effects noback_stribeck,load_path_backlash --json",
                       formatter_class=Help)
    p.add_argument("data", metavar="DATA.csv", help="measured record (columns in the description above)")
    p.add_argument("--baseline", default="baseline", help="model to start from: full | baseline | FILE (default baseline)")
    p.add_argument("--effects", default=None, metavar="ID,...",
                   help=f"candidates to consider (default all: {', '.join(known_ids())})")
    p.add_argument("--out", default=None, metavar="DIR", help="write DIR/diagnosis.html and DIR/extended-config.yaml")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--seed", type=int, default=0, help="seed of the null-distribution replicates")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: up to 2)")
    p.add_argument("--load-bandwidth", type=float, default=None, metavar="HZ",
                   help="replay the recorded load low-passed at HZ, zero phase (the load cell's noise is not a force the "
                        "rig applied; default 10, for a load actuator of a few Hz: the calibration's disk damping and load "
                        "delay then hold the rig's value far more often than replayed raw); 0: the record as it is; stated "
                        "in the summary and the JSON's `replay`")
    p.set_defaults(func=run)


def _effects(text: str | None) -> list[str] | None:
    if text is None:
        return None
    ids = [s.strip() for s in text.split(",") if s.strip()]
    known = known_ids()
    for e in ids:
        if e not in known:
            import difflib
            hint = difflib.get_close_matches(e, known, n=1)
            more = f" (did you mean '{hint[0]}'?)" if hint else f" (known: {', '.join(known)})"
            raise InputError(f"--effects: unknown candidate '{e}'{more}")
    if not ids:
        raise InputError("--effects: give at least one candidate id")
    return ids


def run(args) -> int:
    from thsa_verify.verification.diagnosis.data import read_measured
    from thsa_verify.verification.diagnosis.output import as_json, summary, write_extended_config
    from thsa_verify.verification.diagnosis.pipeline import diagnose

    effects = _effects(args.effects)
    if args.jobs is not None and args.jobs < 1:
        raise InputError("--jobs: at least 1")
    from thsa_verify.verification.diagnosis.replay import DEFAULT_LOAD_BANDWIDTH_HZ, LOAD_BANDWIDTH_MIN_HZ
    bw = (DEFAULT_LOAD_BANDWIDTH_HZ or 0.0) if args.load_bandwidth is None else args.load_bandwidth
    if not (bw >= 0.0 and math.isfinite(bw)):
        raise InputError(f"--load-bandwidth: {bw:g} Hz: a bandwidth >= 0 (0: the record as it is)")
    out_dir = Path(args.out) if args.out else None
    if out_dir is not None:
        if out_dir.exists() and not out_dir.is_dir():
            raise InputError("--out: exists and is not a folder", path=str(out_dir))
        if not out_dir.resolve().parent.is_dir():
            raise InputError("--out: its parent folder does not exist", path=str(out_dir))
    try:
        base = load_config(args.baseline)
    except ConfigError as exc:
        raise InputError(f"--baseline: {exc}") from None
    measured = read_measured(args.data)
    if bw > 0.0 and not LOAD_BANDWIDTH_MIN_HZ <= bw < 0.5 / measured.dt:
        raise InputError(f"--load-bandwidth: {bw:g} Hz: between {LOAD_BANDWIDTH_MIN_HZ:g} Hz and the record's Nyquist "
                         f"frequency {0.5 / measured.dt:g} Hz (0: the record as it is)", path=str(args.data))
    d = diagnose(measured, base, effects=effects, seed=args.seed, jobs=args.jobs,
                 load_bw=bw if bw > 0.0 else None)
    result = as_json(d)
    if out_dir is not None:
        from thsa_verify.reports.diagnosis_report import write_diagnosis
        out_dir.mkdir(exist_ok=True)
        write_extended_config(d, args.data, out_dir / "extended-config.yaml")
        meta = {"data": str(args.data), "base": d.base.name, "duration_s": measured.duration_s,
                "rate_hz": 1.0 / measured.dt, "seed": args.seed, "wall_s": d.timing["wall_s"], "jobs": d.timing["jobs"],
                "when": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                "extended_config": str(out_dir / "extended-config.yaml")}
        write_diagnosis(out_dir / "diagnosis.html", result, d.series, d.discrepancy, meta)
    if args.json:
        print(json.dumps(result))
    else:
        print(summary(d, args.data))
        if out_dir is not None:
            print(f"wrote {out_dir / 'diagnosis.html'} and {out_dir / 'extended-config.yaml'}; the suite on the extended "
                  f"model: verify run --config {out_dir / 'extended-config.yaml'} --out DIR, then verify diff")
    return EXIT_UNEXPLAINED if result["unexplained"] else EXIT_EXPLAINED
