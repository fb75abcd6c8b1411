"""`verify simulate --solver`: the solver chosen on the command line, reported in the JSON; the default is adaptive."""
import json

import pytest

from thsa_verify.verification.cli.app import main


def test_simulate_with_either_solver_reports_it_and_detects_the_jam(capsys):
    assert main(["simulate", "paper-5.3-jam", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["solver"]["solver"] == "adaptive" and data["solver"]["accepted steps"] > 0   # the default
    assert data["faults"]["detected"] is True and data["faults"]["monitor"] == "jam"
    assert main(["simulate", "paper-5.3-jam", "--solver", "fixed", "--json"]) == 0
    fixed = json.loads(capsys.readouterr().out)
    assert fixed["solver"]["solver"] == "fixed"
    assert fixed["fingerprint"] != data["fingerprint"]      # evidence of one solver is not the other's
    assert fixed["faults"]["detection_time_s"] == pytest.approx(data["faults"]["detection_time_s"], abs=1e-3)
    assert main(["simulate", "paper-5.3-jam", "--solver", "adaptive", "--json"]) == 0
    named = json.loads(capsys.readouterr().out)
    assert named["fingerprint"] == data["fingerprint"] and named["faults"] == data["faults"]


def test_unknown_solver_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "paper-5.3-jam", "--solver", "adaptiv"])
    assert exc.value.code == 2
    assert "invalid choice: 'adaptiv'" in capsys.readouterr().err
