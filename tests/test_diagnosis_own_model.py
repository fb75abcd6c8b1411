"""Diagnosis on our own model's record: a calibration fitted before the effect must not keep what it absorbed.

On the 5.2 record (one speed reversal under 29 kN) a pawl clearance delays the no-back's engagement
once; a calibration fitted without the clearance takes up a third of that delay (command delay,
phase margin, efficiency against the current-sensor gain), and local joint steps from there stayed
in that basin (2.74 deg named for 4.0). The selected model is now refined with the calibration
re-fitted in full with the effect in it (pipeline.refine_selected: a ladder of the clearance's
size, the calibration fitted from its own starts at each point): the clearance and the file's
calibration values come back. A 24.5 s record: about 2 min, so `slow` (the acceptance check
`run-all diagnose` runs the same record).
"""
from __future__ import annotations

import json
import random

import pytest

from thsa_verify.verification.cli.app import main


def _noisy(src, dst, seed: int) -> None:
    """White noise 0.05 on the two fitted channels (as the acceptance check adds it)."""
    rng = random.Random(seed)
    lines = src.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    cols = lines[head].split(",")
    idx = [cols.index("trim_speed_mm_s"), cols.index("motor_current_A")]
    for i in range(head + 1, len(lines)):
        cells = lines[i].split(",")
        for k in idx:
            cells[k] = f"{float(cells[k]) + rng.gauss(0.0, 0.05):.6g}"
        lines[i] = ",".join(cells)
    dst.write_text("\n".join(lines) + "\n")


@pytest.mark.slow
def test_hidden_pawl_clearance_on_a_single_reversal_is_not_absorbed_by_the_calibration(tmp_path, capsys):
    clean, noisy = tmp_path / "clean.csv", tmp_path / "measured.csv"
    assert main(["simulate", "paper-5.2-triangular-speed", "--config", "baseline", "--with",
                 "noback_rotary_backlash:clearance_deg=4.0", "--csv", str(clean)]) == 0
    _noisy(clean, noisy, 7)
    capsys.readouterr()
    assert main(["diagnose", str(noisy), "--baseline", "baseline", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    top = result["causes"][0]
    assert top["effect"] == "noback_rotary_backlash"
    assert top["parameters"]["clearance_deg"] == pytest.approx(4.0, rel=0.1)
    cal = {r["key"]: r for r in result["calibration"]}
    # the data come from the file's own values: the calibration must find them, not a compensating set
    assert cal["gearbox.eta"]["value"] == pytest.approx(0.625, rel=0.03)
    assert cal["control.omega_c"]["value"] == pytest.approx(115.0, rel=0.05)
    assert result["gain"]["extended"]["heldout_error"] < 1.5
