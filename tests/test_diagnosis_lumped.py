"""Diagnosis on records of a differently built rig (tests/rig/lumped.py, issue 10).

The lumped rig is written from the paper without the project's model: one rigid rotating body, an
ideal current source, a textbook PI speed loop, the no-back's disk friction by Table 1 and Fig. 6,
the pawl clearance as a play operator, the disks' stiction as a Karnopp stick band, a quasi-static
load path, scipy's RK45. The diagnosis gets only its CSV and the `baseline` model. A hidden pawl
clearance must be named first and recovered within 35 %; on a record with nothing hidden no physical effect may be named (what the lumped
model does differently from ours may remain as an unexplained discrepancy: that is the honest
answer, not a failure). Each record is 8 s at 1 kHz; the clearance record is diagnosed against the
clearance and the two effects it is likeliest to be taken for, the null record against all six.
"""
from __future__ import annotations

import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from rig.lumped import LumpedRecord, LumpedRig, disk_forces, draw_lumped, record, simulate_lumped  # noqa: E402
from rig.cli import PHYSICAL, diagnose, physical  # noqa: E402

from thsa_verify.verification.diagnosis.excitation import excitation_case  # noqa: E402
from thsa_verify.verification.diagnosis.pipeline import NOISE_LEVEL_LIMIT  # noqa: E402

DURATION_S = 8.0


def lumped_record(tmp_path, name: str, clearance_deg: float) -> Path:
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    case = excitation_case(int(rng.integers(1_000_000)), DURATION_S)
    return record(case, LumpedRecord(clearance_deg=clearance_deg), LumpedRig(), rng,
                  tmp_path / f"{name.replace(' ', '-')}.csv")


def test_disk_forces_share_the_preload_until_one_side_is_unloaded():
    # Fig. 6: below 2 F_p both disks carry load; tension loads the lower one
    assert disk_forces(0.0, 500.0) == (500.0, 500.0)
    assert disk_forces(600.0, 500.0) == (200.0, 800.0)
    assert disk_forces(-600.0, 500.0) == (800.0, 200.0)
    assert disk_forces(29000.0, 500.0) == (0.0, 29000.0)


@pytest.mark.parametrize("load_N", [20000.0, -20000.0, 800.0])
def test_the_lumped_no_back_holds_the_load_at_standstill_without_current(load_N):
    # section 3.3, Fig. 7 (a): at rest the blocked ratchet's friction disk holds the load torque by stiction.
    # Without the stick band the screw creeps, back-driven through the tanh of the disk friction, and the
    # speed loop builds a holding current (0.29 A at 20 kN on the default rig, 0.2-0.27 A in the drawn records).
    t = np.array([0.0, 2.0])
    out = simulate_lumped(LumpedRig(), t, np.zeros(2), t, np.full(2, load_N), 2.0)
    assert np.max(np.abs(out["motor_current_A"])) < 1e-3
    assert np.max(np.abs(out["trim_speed_mm_s"])) < 1e-3


def test_the_lumped_screw_breaks_away_when_the_motor_torque_exceeds_the_disk_capacity():
    # the stick band must not hold a driven screw: a commanded 2 mm/s against 20 kN is tracked
    t = np.array([0.0, 0.2, 2.0])
    out = simulate_lumped(LumpedRig(), t, np.array([0.0, 2.0, 2.0]), t, np.full(3, 20000.0), 2.0)
    late = out["time_s"] > 1.0
    assert np.mean(out["trim_speed_mm_s"][late]) == pytest.approx(2.0, rel=0.02)


@pytest.mark.slow
def test_pawl_clearance_on_the_lumped_rig_is_named_first_and_recovered(tmp_path, capsys):
    hidden = 5.0
    path = lumped_record(tmp_path, "lumped clearance", hidden)
    result = diagnose(capsys, path, "--effects", "noback_rotary_backlash,gear_backlash,load_path_backlash")
    causes = physical(result)
    assert causes, f"nothing named ({result['headline']})"
    assert causes[0]["effect"] == "noback_rotary_backlash", [c["effect"] for c in causes]
    assert causes[0]["parameters"]["clearance_deg"] == pytest.approx(hidden, rel=0.35)
    assert result["gain"]["extended"]["heldout_error"] < result["gain"]["calibrated"]["heldout_error"]


@pytest.mark.slow
def test_null_record_of_the_lumped_rig_names_nothing_physical(tmp_path, capsys):
    path = lumped_record(tmp_path, "lumped null", 0.0)
    result = diagnose(capsys, path)
    assert physical(result) == [], [(c["effect"], c["parameters"]) for c in result["causes"]]
    # what the lumped model does differently may stay unexplained, but then the headline must say so
    held = result["gain"]["extended"]["heldout_error"]
    un = result["unexplained"]
    assert (un is not None) == (held > NOISE_LEVEL_LIMIT), (held, un)
    if un is not None:
        assert "Unexplained discrepancy" in result["headline"] and not result["headline"].startswith("No significant")
    # the calibration took up what it can (efficiency, loop tuning, delays, sensor scaling)
    assert result["gain"]["calibrated"]["heldout_error"] < result["gain"]["baseline"]["heldout_error"]


# The lumped rig's other hidden effects, each on a rig whose own calibration quantities are drawn too
# (rig.lumped.draw_lumped: efficiency, loop tuning, viscous loss below the hidden range, delays, sensor
# gains and offsets, noise colour, the disk friction's sign regularisation), diagnosed against the
# hidden effect and the two it is likeliest to be taken for.
LUMPED_RIVALS = {
    "screw_nut_friction": ("motor_viscous_friction", "noback_stribeck"),
    "motor_viscous_friction": ("screw_nut_friction", "noback_stribeck"),
}


# Documented failures, kept visible (strict xfail: each must start passing to be removed).
# Session 8: the motor viscous loss passes since the rig's no-back holds by stiction (the stick band of
# rig.lumped): f_v 0.972e-3 [0.946e-3, 1.036e-3] for 0.957e-3, where it was named at 1.33e-3 (+39 %) with the
# calibration pulled to its bounds by the holding current the rig needed at standstill (0.2-0.29 A at 20 kN).
# The screw-nut friction (f_c 0.01746 hidden) still fails: accepted alone at step 1 (f_c 0.0076), dropped at
# the final re-test (BIC gain -150, held-out gain -0.006), headline an unexplained 2.90 noise units at the
# speed reversals (motor current). The cause, measured on this record (session 8): f_c is nearly collinear
# with the gear efficiency and the current gain here. Every phase of this record is at |F| ~ 21 kN and in
# both the aiding and the opposing phase the motor drives, so f_c adds a fixed ~1.75 A to |I| while 1/eta
# and the gain scale |I|; only the aiding/opposing ratio (1.36 without f_c, 1.21 with it) tells them apart.
# With the calibration re-fitted at each point, f_c 0.0086 and 0.0172 give whitened SSR 58.5 k and 58.6 k
# (eta 0.517 and 0.650): the profile is flat, and the rig's reversal transients tilt it (an ideal current
# source on a rigid body: +-4 A misfits lasting ms; the 100 ms after each reversal, 5 % of the samples, hold
# 80 % of the SSR). Down-weighting those transients alone moved f_c to 0.006-0.015 depending on the start.
LUMPED_KNOWN_OPEN = {
    "screw_nut_friction": "accepted alone at step 1 (f_c 0.0076), dropped at the re-test; unexplained 2.90 noise units",
}


@pytest.mark.slow
@pytest.mark.parametrize("effect", [pytest.param(e, marks=pytest.mark.xfail(strict=True, reason=LUMPED_KNOWN_OPEN[e]))
                                    if e in LUMPED_KNOWN_OPEN else e for e in LUMPED_RIVALS])
def test_friction_hidden_in_a_drawn_lumped_rig_is_named_first_and_recovered(tmp_path, capsys, effect):
    rng = np.random.default_rng(zlib.crc32(f"lumped {effect}".encode()))
    case = excitation_case(int(rng.integers(1_000_000)), DURATION_S)
    rig, rec, (_e, values) = draw_lumped(rng, effect)
    path = record(case, rec, rig, rng, tmp_path / f"lumped-{effect}.csv")
    result = diagnose(capsys, path, "--effects", ",".join((effect,) + LUMPED_RIVALS[effect]))
    causes = physical(result)
    assert causes, f"nothing named ({result['headline']}); {[(c['effect'], c['failed']) for c in result['candidates']]}"
    assert causes[0]["effect"] == effect, [c["effect"] for c in causes]
    (name, true), = values.items()
    assert causes[0]["parameters"][name] == pytest.approx(true, rel=0.35), (causes[0]["parameters"], true)
