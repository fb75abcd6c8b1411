"""Diagnosis on records of a rig that is not the diagnosing model (tests/rig/drawn.py).

The rig draws what every real rig gets wrong (efficiency, speed-loop tuning, damping, viscous loss,
input delays, sensor gains and offsets), runs at another step with other contact regularisation,
adds coloured noise and a slow drift, then hides one effect at a drawn value. Only the CSV reaches
``verify diagnose``. Each of the six effects is hidden once, each from its own seed (the seed and
the excitation differ per effect), against itself and the two effects it is likeliest to be taken
for; one null record and one with a discrepancy no effect explains, against all six; the 30 + 20
record sweep with coverage, against all six, is ``tools/bench_diagnose_rig.py``. Records are 8 s at
1 kHz to keep the suite fast.
"""
from __future__ import annotations

import math
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from rig.drawn import draw_rig, record  # noqa: E402
from rig.cli import PHYSICAL, diagnose, physical  # noqa: E402

from thsa_verify.model.params import load_config  # noqa: E402
from thsa_verify.verification.cli.app import main  # noqa: E402
from thsa_verify.verification.diagnosis.excitation import excitation_case  # noqa: E402

DURATION_S = 8.0
TOLERANCE = {"noback_stribeck": {"mu_s_m": 0.35}}   # omega_st is poorly identified: only mu_s is checked
TOL = 0.35
# The effects an engineer could take the hidden one for (candidates.CONFUSABLE and the same windows): each
# hidden-effect record is diagnosed against these three (the suite's time budget); the null record and the
# unexplained one against all six, and tools/bench_diagnose_rig.py always against all six.
RIVALS = {
    "noback_rotary_backlash": ("gear_backlash", "load_path_backlash"),
    "load_path_backlash": ("noback_rotary_backlash", "gear_backlash"),
    "gear_backlash": ("noback_rotary_backlash", "load_path_backlash"),
    "noback_stribeck": ("motor_viscous_friction", "noback_rotary_backlash"),
    "screw_nut_friction": ("motor_viscous_friction", "noback_stribeck"),
    "motor_viscous_friction": ("screw_nut_friction", "noback_stribeck"),
}


def rig_record(tmp_path, name: str, hidden: str | None):
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    case = excitation_case(int(rng.integers(1_000_000)), DURATION_S)
    d = draw_rig(rng, hidden)
    return record(case, d, rng, tmp_path / f"{name.replace(' ', '-')}.csv"), d


# A documented failure is kept visible here (strict xfail: it must start passing to be removed). The load-path
# backlash was one until the cross-validation fold refits were simulated (now for every candidate that passes
# the other tests) and the selected model re-fitted along a ladder of its own parameter (pipeline.refine_selected):
# 0.269 mm for 0.441 with cv -1.39 before, 0.441 [0.439, 0.445] mm after.
KNOWN_OPEN: dict[str, str] = {}


# One diagnosis on a drawn rig takes 1-3 min on this machine: the default suite hides the pawl clearance (the
# paper's principal effect, with the report written); the other five effects run with `pytest -m slow`
# (about 10 min), and tools/bench_diagnose_rig.py draws 50 records.
IN_DEFAULT_SUITE = ("noback_rotary_backlash",)


def _marks(e: str) -> list:
    marks = [] if e in IN_DEFAULT_SUITE else [pytest.mark.slow]
    if e in KNOWN_OPEN:
        marks.append(pytest.mark.xfail(strict=True, reason=KNOWN_OPEN[e]))
    return marks


@pytest.mark.parametrize("effect", [pytest.param(e, marks=_marks(e)) for e in PHYSICAL])
def test_hidden_effect_on_a_drawn_rig_is_named_first_and_recovered(tmp_path, capsys, effect):
    path, d = rig_record(tmp_path, f"rig {effect}", effect)
    out_dir = tmp_path / "out"
    extra = ["--effects", ",".join((effect,) + RIVALS[effect])]
    if effect == "noback_rotary_backlash":
        extra += ["--out", str(out_dir)]
    result = diagnose(capsys, path, *extra)
    causes = physical(result)
    assert causes, f"nothing named ({result['headline']}); candidates: {[(c['effect'], c['failed']) for c in result['candidates']]}"
    top = causes[0]
    # named first: a rival on top with the hidden effect only "ambiguous with" it is not a hit
    assert top["effect"] == effect, [(c["effect"], c["evidence"]["ambiguous_with"]) for c in causes]
    _, values = d.hidden
    checked = TOLERANCE.get(effect, {k: TOL for k in values})
    for k, tol in checked.items():
        assert top["parameters"][k] == pytest.approx(values[k], rel=tol), (k, top["parameters"][k], values[k])
    gain = result["gain"]
    assert gain["extended"]["heldout_error"] < gain["calibrated"]["heldout_error"]
    # the interval's model-form allowance says what it is made of: the whole step error and the delays held a
    # record sample off their values among them
    for k in values:
        parts = top["interval_parts"][k]
        srcs = set(parts["model_form_shifts"])
        assert any(s.startswith("replay step") for s in srcs) and any(s.startswith("replay.delay_load held") for s in srcs)
        # replayed low-passed (the default), the applied load's bandwidth is uncertain: half and twice it
        assert any(s.startswith("recorded load low-passed at 5 .. 20 Hz") for s in srcs), srcs
        assert parts["allowance"] == pytest.approx(math.sqrt(sum(v * v for v in parts["model_form_shifts"].values())))
    # the calibration absorbed the rig's efficiency and current-sensor gain: on one load sign they trade off,
    # their ratio is what the record fixes, and it lies near the drawn rig's (not at the file's 1 / 0.625)
    cal = {r["key"]: r for r in result["calibration"]}
    g, _o = d.sensor["motor_current_A"]
    assert cal["sensor.current_gain"]["value"] / cal["gearbox.eta"]["value"] == pytest.approx(
        g / d.sets["gearbox.eta"], rel=0.06)
    if effect == "noback_rotary_backlash":  # the outputs of --out, once: extended configuration and report
        cfg = load_config(out_dir / "extended-config.yaml")
        assert cfg.effects["noback_rotary_backlash"] is True
        assert cfg.params["noback.clearance"].value == pytest.approx(top["parameters"]["clearance_deg"], rel=1e-4)
        assert cfg.params["gearbox.eta"].source.startswith("calibrated:")
        html = (out_dir / "diagnosis.html").read_text()
        assert "noback_rotary_backlash" in html and "<svg" in html and "verify run --config" in html
        assert "src=" not in html and "<link" not in html and 'href="http' not in html


def test_null_rig_names_nothing_physical_and_calibrates_the_sensor(tmp_path, capsys):
    path, d = rig_record(tmp_path, "rig null", None)
    result = diagnose(capsys, path)
    assert physical(result) == [], [(c["effect"], c["parameters"]) for c in result["causes"]]
    assert not any(c["accepted"] for c in result["candidates"] if c["effect"] in PHYSICAL)
    assert result["unexplained"] is None and "Unexplained" not in result["headline"]
    cal = {r["key"]: r for r in result["calibration"]}
    g, _o = d.sensor["motor_current_A"]
    # efficiency and current gain trade off on one load sign; their product is what the record fixes
    eta_true = d.sets["gearbox.eta"]
    assert cal["sensor.current_gain"]["value"] / cal["gearbox.eta"]["value"] == pytest.approx(g / eta_true, rel=0.06)
    assert result["gain"]["calibrated"]["heldout_error"] < 0.5 * result["gain"]["baseline"]["heldout_error"]
    # the calibration's intervals, on a record without causes too, are the local ones widened by the model-form
    # allowance (the rig's other contact regularisation and step): the fitted values move under those variants
    with_iv = [r for r in result["calibration"] if r["interval"] is not None]
    assert with_iv and all(r["allowance"] is not None and r["allowance"] >= 0.0 for r in with_iv)
    assert any(r["allowance"] > 0.0 for r in with_iv if r["group"] == "parameters")
    assert any(r["allowance"] > 0.0 for r in with_iv if r["group"] == "sensor")
    # an input delay is known to no better than one sample of the record (1 ms at 1 kHz): its own interval is
    # widened by at least that, whatever its narrow local one says
    for key in ("replay.delay_command", "replay.delay_load"):
        assert cal[key]["allowance"] >= 1e-3 * (1.0 - 1e-9), (key, cal[key]["allowance"])


def test_standstill_record_is_a_clear_error_not_a_sensor_gain_of_zero(tmp_path, capsys):
    flat = tmp_path / "flat.csv"
    flat.write_text("time_s,speed_cmd_mm_s,load_force_N,trim_speed_mm_s,motor_current_A\n"
                    + "\n".join(f"{i / 1000:.3f},0,0,0,1.0" for i in range(3000)) + "\n")
    status = main(["diagnose", str(flat), "--json"])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "does not excite" in err and "flat.csv" in err


def test_unexplained_discrepancy_is_reported_where_no_candidate_can_explain_it(tmp_path, capsys):
    """A current step the model has no effect for (a 1.5 A jump half-way, e.g. a second load on the bus)."""
    path, _d = rig_record(tmp_path, "rig unexplained", None)
    lines = path.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    cols = lines[head].split(",")
    ti, ci = cols.index("time_s"), cols.index("motor_current_A")
    for i in range(head + 1, len(lines)):
        cells = lines[i].split(",")
        t = float(cells[ti])
        if 3.0 <= t <= 3.6:
            cells[ci] = f"{float(cells[ci]) + 1.5:.7g}"
        lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    result = diagnose(capsys, path)
    un = result["unexplained"]
    assert un is not None and un["noise_units"] > un["limit"]
    assert result["headline"].count("Unexplained discrepancy") == 1 and "noise units" in result["headline"]
    assert un["channel_noise_units"]["motor_current_A"] > un["limit"]


@pytest.mark.slow
def test_a_near_miss_stuck_in_a_local_minimum_is_refined_and_named():
    """Bench seed 1000, record 22 (tools/bench_diagnose_rig.py): b_pb 0.518 mm hidden in 25 s. The screening fit
    stopped at 0.084 mm with a simulated CV of -0.02 and nothing was named, although the candidate was significant
    and 99 % in its load-reversal windows. Refined as a selected cause (pipeline.near_misses), it is named near its
    true value. ~90 s."""
    import tempfile

    from thsa_verify.model.params import resolve
    from thsa_verify.verification.diagnosis.data import read_measured
    from thsa_verify.verification.diagnosis.pipeline import diagnose as run_diagnosis

    from rig.drawn import RigDraw

    rng = np.random.default_rng(1000 + 21)
    case = excitation_case(int(rng.integers(1_000_000)), 25.0)
    draw_rig(rng, "load_path_backlash")   # advances the generator as the bench does (one draw more than then: the
    #                                       mesh damping, so the noise is not that record's); the rig is pinned below
    # the rig as drawn then (before 6e21b1c widened the damping and speed-gain ranges and changed the rig's step)
    d = RigDraw(sets={"gearbox.eta": 0.5464096398854391, "control.omega_c": 148.96005850933997,
                      "control.pm_target": 52.257941333437955, "load_path.d_ds": 16229.395497396952,
                      "screw.v_slide": 1.8733069149531976, "noback.k_stick": 265190.6998318441,
                      "brake.k_stick": 555.3505361987737},
                delays={"delay_command": 0.0036886264229354085, "delay_load": 0.003917117566339189},
                sensor={"motor_current_A": (0.9118037193639105, -0.01946382963610996),
                        "trim_speed_mm_s": (1.02733160165242, 0.0025682666482994207)},
                hidden=("load_path_backlash", {"b_pb_mm": 0.5179}), notes={"f_v": 0.00013030838091263164})
    with tempfile.TemporaryDirectory() as tmp:
        m = read_measured(record(case, d, rng, Path(tmp) / "rig.csv", dt=2.0e-5))
    true = d.hidden[1]["b_pb_mm"]
    dg = run_diagnosis(m, resolve("baseline"), seed=21, jobs=2)
    assert [v.candidate.id for v in dg.causes][:1] == ["load_path_backlash"]
    assert abs(dg.causes[0].parameters["b_pb_mm"] - true) <= 0.1 * true


def _named_and_covered(result: dict, d) -> dict:
    """The hidden load-path backlash is the first physical cause, within TOL, its interval holding it; that cause."""
    causes = physical(result)
    assert causes and causes[0]["effect"] == "load_path_backlash", result["headline"]
    true = d.hidden[1]["b_pb_mm"]
    assert causes[0]["parameters"]["b_pb_mm"] == pytest.approx(true, rel=TOL)
    lo, hi = causes[0]["intervals"]["b_pb_mm"]
    assert lo <= true <= hi, (lo, hi, true)
    return causes[0]


@pytest.mark.slow
def test_a_load_path_backlash_the_calibration_takes_up_again_survives_the_final_re_test(tmp_path, capsys):
    """tools/bench_diagnose_rig.py --seed 9800, record 42 (a 25 s record, drawn as the bench draws it): a
    1.029 mm load-path backlash, selected at 0.20 mm, refined to 0.82 mm with the calibration re-fitted; the
    calibration re-polished without it takes part of it up again (the disk damping to 1.8e5 N s/m against
    the rig's 2.8e4), and the re-test fitted from there and the member's value alone dropped it (BIC gain
    -11 k), naming nothing (the load replayed low-passed at 10 Hz). Started from the joint fit as a whole it is
    named and recovered. (The rig now also draws its mesh damping, after its other quantities: the rig is the
    bench's with that one more difference, the noise another draw.)"""
    rng = np.random.default_rng(9800 + 41)
    case = excitation_case(int(rng.integers(1_000_000)), 25.0)
    d = draw_rig(rng, "load_path_backlash")
    path = record(case, d, rng, tmp_path / "bench-9800-42.csv")
    result = diagnose(capsys, path)   # against all six, the load low-passed (the default), as measured
    _named_and_covered(result, d)


@pytest.mark.slow
def test_a_load_path_backlash_whose_fit_collapsed_into_the_calibration_is_restarted_in_its_own_range(tmp_path, capsys):
    """tools/bench_diagnose_rig.py --seed 10100, record 2 (drawn as the bench draws it) with the rig's mesh damping
    set to 100 N m s/rad (the top of its range): a 0.372 mm load-path backlash that the calibration fitted without
    it takes up (disk damping 2.1e4 N s/m for the rig's 1.3e5); fitted from there its value collapsed to 0.0085 mm
    (at its bound, BIC gain 479 but a held-out loss), so no test passed and it was no near miss. Restarted in its
    own range with the calibration fitted afresh (pipeline.grid_profile: SSR 52 k against 358 k) and selected again
    from that joint fit, it is named and recovered."""
    rng = np.random.default_rng(10100 + 1)
    case = excitation_case(int(rng.integers(1_000_000)), 25.0)
    d = draw_rig(rng, "load_path_backlash")
    d.sets["gearbox.d_g"] = 100.0
    path = record(case, d, rng, tmp_path / "bench-10100-2.csv")
    result = diagnose(capsys, path)
    top = _named_and_covered(result, d)
    assert top["evidence"]["rescue"], "named without the rescue: the record no longer exercises it"


def test_a_collapsed_candidates_restart_that_ends_at_its_no_effect_value_ends_its_rescue():
    """pipeline.still_collapsed: the restart's result judged on the effect's size, within decision.BOUND_MARGIN
    (1 %) of its range of the no-effect value (gear backlash 0 deg over 0-5 deg; the Stribeck rise's mu_s at the
    kinetic mu_c, 4.5e-3 m in Table 2), not on its second parameter (omega_st has no no-effect value); a small
    size that is not the effect vanishing (a load-path backlash at 0.084 mm, 4 % of its 0-2 mm range) goes on to
    be refined."""
    from thsa_verify.model.params import resolve
    from thsa_verify.verification.diagnosis import pipeline
    from thsa_verify.verification.diagnosis.candidates import candidates

    by_id = {c.id: c for c in candidates(resolve("baseline"))}

    def state(effect, *values):
        specs = list(by_id[effect].params)
        return pipeline.ModelState(specs, list(values), {}, [effect], 1.0)

    mu_c = 4.5e-3   # model/parameters/full.yaml noback.mu_c (Table 2)
    assert pipeline.still_collapsed(state("gear_backlash", 0.013), "gear_backlash")
    assert not pipeline.still_collapsed(state("gear_backlash", 1.0), "gear_backlash")
    assert pipeline.still_collapsed(state("noback_stribeck", mu_c + 4e-6, 200.0), "noback_stribeck")
    assert not pipeline.still_collapsed(state("noback_stribeck", 2.0 * mu_c, 200.0), "noback_stribeck")
    assert not pipeline.still_collapsed(state("noback_stribeck", 0.5 * mu_c, 200.0), "noback_stribeck")
    assert not pipeline.still_collapsed(state("load_path_backlash", 0.084), "load_path_backlash")
    assert pipeline.still_collapsed(state("load_path_backlash", 0.0085), "load_path_backlash")
    assert not pipeline.still_collapsed(state("gear_backlash", 0.013), "load_path_backlash")
