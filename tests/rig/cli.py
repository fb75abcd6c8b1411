"""What the rig tests ask of `verify diagnose`: run it on a record as a user would, read its JSON."""
from __future__ import annotations

import json

from thsa_verify.verification.cli.app import main

# The effects whose naming counts as a physical discovery (the sensor nuisances do not).
PHYSICAL = ("noback_rotary_backlash", "load_path_backlash", "noback_stribeck", "gear_backlash", "screw_nut_friction",
            "motor_viscous_friction")


def diagnose(capsys, path, *extra) -> dict:
    status = main(["diagnose", str(path), "--json", "--seed", "3", *extra])
    out = capsys.readouterr()
    result = json.loads(out.out)
    # explained: 0; a discrepancy left above the noise level: 3 (verify diagnose --help)
    assert status == (3 if result["unexplained"] else 0), (status, out.err, result["headline"])
    return result


def physical(result: dict) -> list[dict]:
    return [c for c in result["causes"] if c["effect"] in PHYSICAL]
