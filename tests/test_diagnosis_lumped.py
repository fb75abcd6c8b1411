"""Diagnosis on records of a differently built rig (tests/rig/lumped.py, issue 10).

The lumped rig is written from the paper without the project's model: one rigid rotating body, an
ideal current source, a textbook PI speed loop, the no-back's disk friction by Table 1 and Fig. 6,
the pawl clearance as a play operator, a quasi-static load path, scipy's RK45. The diagnosis gets
only its CSV and the `baseline` model. A hidden pawl clearance must be named first and recovered
within 35 %; on a record with nothing hidden no physical effect may be named (what the lumped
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
from rig.lumped import LumpedRecord, LumpedRig, disk_forces, draw_lumped, record  # noqa: E402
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


# Documented failures, kept visible (strict xfail: each must start passing to be removed). Measured at 9cdfa86,
# 8 s records: on the lumped rig the screw-nut friction (f_c drawn) passes every test alone at step 1 and is
# then not named, the headline an unexplained 3.10 noise units at the speed reversals (motor current); the motor
# viscous loss is named first at 1.33e-3 N m s/rad for 0.957e-3 (+39 %): speed-proportional losses this rig
# has and the model has not (its disk friction's tanh sign, its power-flow blend) go into f_v.
# Session 7 (tools: the record of each test, re-fitted with the hidden value held; the calibration re-fitted 12-20 LM
# iterations): the cause is the calibration, not the candidate. The current residual is dominated by +-4 A spikes
# at each speed reversal (this rig's reversal transient: ideal current source, rigid body, its PI), and the
# Gaussian criterion trades the levels for them: on the screw-nut record, with f_c held at the rig's 0.01746 the
# calibration comes back to the rig's own values (eta 0.654 for 0.662, current gain 1.020 for 1.033), yet its
# SSR is above that at f_c 0.0105, because inside the speed-reversal windows (54 % of the record) the SSR rises
# with f_c (a larger current step, a larger timing misfit) while outside them it falls. On the viscous record
# the calibration sits far from the rig (current gain 0.868 for 1.026, eta 0.52 for 0.586, phase margin at its
# bound), so f_v x gain (1.15e-3) is near the rig's (0.98e-3) while f_v alone is +39 %. Also: at standstill this
# rig needs motor current to hold the load (0.2-0.27 A at 20 kN after a stop: its disk friction is a tanh of the
# speed, with no static friction), a real no-back holds without; the current drift terms reach their bounds on it.
LUMPED_KNOWN_OPEN = {
    "screw_nut_friction": "accepted alone at step 1, not named in the end; unexplained 3.10 noise units",
    "motor_viscous_friction": "named first, f_v +39 % (the rig's other speed-proportional losses absorbed)",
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
