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
from rig.lumped import LumpedRecord, LumpedRig, disk_forces, draw_lumped, held, record, simulate_lumped  # noqa: E402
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
    # Session 7's rig had no stick band, and its blend of the two disks' friction was not zero at rest
    # (0.5 mu_c (F_u - F_l): 45 N m at 20 kN, above the load's 38 N m), so the screw was pushed against the
    # load and the speed loop built a current to hold it (0.29 A at 20 kN on the default rig).
    t = np.array([0.0, 2.0])
    out = simulate_lumped(LumpedRig(), t, np.zeros(2), t, np.full(2, load_N), 2.0)
    assert np.max(np.abs(out["motor_current_A"])) < 1e-3
    assert np.max(np.abs(out["trim_speed_mm_s"])) < 1e-3


def test_the_lumped_screw_stays_held_after_a_stop_with_the_loop_still_pushing():
    # a rise against 20 kN, then a stop: the speed loop's integrator keeps a current, the disks hold the rest
    t = np.array([0.0, 0.2, 1.0, 1.2, 3.0])
    out = simulate_lumped(LumpedRig(), t, np.array([0.0, 2.0, 2.0, 0.0, 0.0]), t, np.full(5, 20000.0), 3.0)
    late = out["time_s"] > 2.0
    assert np.max(np.abs(out["trim_speed_mm_s"][late])) < 1e-3
    assert np.max(np.abs(out["motor_current_A"][late])) > 0.5


@pytest.mark.parametrize("load_N, current_A, expected", [
    (20000.0, -1.3, True),    # the motor holds back part of the load: neither way has the torque to move
    (20000.0, 0.0, True),     # the lower disk alone holds the tension (90 N m against 38 N m)
    (20000.0, -2.63, False),  # eta i k_t |I| = 43 N m > 38 N m + the unloaded upper disk: it rises
    (-20000.0, 0.0, True),
    (-20000.0, 1.3, True),
])
def test_the_lumped_stick_judges_each_direction_with_its_own_power_flow(load_N, current_A, expected):
    # the screw's way of turning decided from the lossless torque (session 8's first stick band) released a
    # screw held at -1.1 .. -1.5 A under 20 kN: the gear passes the motor's push with losses (eta i T_m) but
    # resists a back-drive amplified (i T_m / eta), so within that band neither direction can start
    rig = LumpedRig()
    N_u, N_l = disk_forces(load_N, rig.F_p)
    assert held(rig, -current_A * rig.k_t, load_N, N_u, N_l) is expected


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
# Session 8: the motor viscous loss passes since the rig's no-back holds by stiction and its disk friction is zero
# at rest (rig.lumped: the stick band, held(), T_nb): f_v 1.129e-3 [0.947e-3, 1.263e-3] for 0.957e-3 (+18 %),
# headline "Cause: motor_viscous_friction; unexplained 2.79 noise units (low-speed windows); calibration at the
# edge of its declared range: control.omega_c, sensor.current_drift". It was named at 1.33e-3 (+39 %) with
# the calibration pulled to its bounds by the current the old rig needed at rest (0.29 A at 20 kN).
# The screw-nut friction (f_c 0.01746 hidden) still fails: accepted alone at step 1 (f_c 0.0059), dropped at
# the final re-test (BIC gain -371, held-out gain -0.03), headline an unexplained 2.89 noise units at the speed
# reversals (motor current) with the efficiency, the crossover and the current gain at their bounds. The cause,
# measured on this record with session 8's first stick band (before held() judged each direction and T_nb was
# made zero at rest; the outcome did not change): f_c is nearly collinear
# with the gear efficiency and the current gain here. Every phase of this record is at |F| ~ 21 kN and in
# both the aiding and the opposing phase the motor drives, so f_c adds a fixed ~1.75 A to |I| while 1/eta
# and the gain scale |I|; only the aiding/opposing ratio (1.36 without f_c, 1.21 with it) tells them apart.
# The rig's reversal transients tilt that valley toward a small f_c (an ideal current source on a rigid body:
# +-4 A misfits lasting ms; the 100 ms after each reversal, 5 % of the samples, hold 80 % of the SSR, and a
# larger f_c means a larger current step there). Even without them the valley is flat: with those 100 ms left
# out and the noise model fitted over steady segments only (a prototype, not kept), and the calibration
# re-fitted at each point, f_c 0.0086 and 0.0172 give whitened SSR 58.5 k and 58.6 k (eta 0.517 and 0.650).
# Session 9 found what flattens it (direct joint fits of the calibration and f_c on this record, white noise):
# the current sensor's offset and drift terms. f_c adds to |I| in the aiding and the opposing phase alike, an
# offset that follows the sign of the load (the sign of I follows the motion); this excitation's load reverses
# once, so an offset with a linear and quadratic drift over the record takes that pattern up: f_c 0.0072 with
# the drift terms at their bounds, 0.0139 with no drift terms. A load reversing three times gives 0.0140 with
# the drift; leaving out the current while the trim is held at rest (where stiction makes it indeterminate:
# the rig's stays where it stopped, the model's relaxes by 1.3 A, 0.34 A more or less at half or twice
# screw.v_slide) gives 0.0166. In the whole diagnosis the two together still fail (f_c 0.0092 at step 1,
# dropped at the re-test), and on the drawn-rig bench the three-reversal excitation lost coverage (23/28) and
# two load-path backlash records: neither was kept (session 9's closing note has the figures).
# Session 10 located what the drift terms take up (direct white-noise fits of the calibration and f_c on this
# record, scratch script): with the 20 ms before and 100 ms after each speed reversal left out, the declared
# drift terms lower the SSR by 90 k (124 k against 214 k without them; eta 0.50 against 0.64), 71 k of it in the
# first and the last 0.5 s, where the trim is held at rest under 21 kN and the current is what the loop's
# integrator left. With that held current left out as well, f_c comes out at 0.0155 (-11 %, eta 0.62, drift
# terms ~0.02 A); with the held current left out but the reversals kept, 0.0117 (-33 %, eta 0.56). So two things
# bias it: the held current (statically indeterminate) and the reversal transients (the rig's current steps
# cleanly, the model's has a shoulder and an overshoot: 1 A RMS over the 0.5 s around each reversal).
# Not the cures: inflating the noise by the declared model-form spread (the RSS of the output shifts under
# calibration.model_form exceeds the noise on 1.7 % of the current samples: the rig differs far beyond our
# regularisation constants): f_c 0.0077, 0.0136 with the held current out; calibrating the current loop's
# bandwidth (control.omega_i 1e3-3e4 rad/s goes to 2e4, the crossover stays at its bound): 0.0072; a crossover
# range up to 400 rad/s (it goes to 381): 0.0055. In the whole diagnosis the held current left out alone
# (residuals.held_at_rest, session 9's code) does not name f_c (BIC gain -201 at step 1, unexplained 3.00
# noise units), and on the drawn-rig bench (seed 9100) it lost a load-path backlash record (12: 0.305 mm, named
# nothing) and the coverage of records 2 and 4 within the first 12 (why is not measured; a guess: the load is
# taken up at rest at the record's start, through the backlash). Not kept. What remains is a likelihood that lets the transient
# windows carry their own dispersion, with the decision statistics (BIC, nulls, CV) on it.
LUMPED_KNOWN_OPEN = {
    "screw_nut_friction": "accepted alone at step 1 (f_c 0.0059), dropped at the re-test; unexplained 2.89 noise units",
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
