"""First-run experience of the command line: help with a description and an example per subcommand,
the case list, the index legend with the paper's values, the compile progress line."""
from __future__ import annotations

import json

import pytest

from thsa_verify.verification.cli import app as cli

COMMANDS = ("init", "simulate", "check", "run", "review", "diff", "export", "explore", "diagnose", "campaign", "mutate")


@pytest.mark.parametrize("command", COMMANDS)
def test_every_subcommand_help_has_a_description_and_an_example(command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    body = out.split("\n\n")
    assert len(body) >= 3 and len(body[1].split()) >= 12, "a description paragraph after the usage"
    assert "example" in out and f"verify {command}" in out.split("example", 1)[1]
    assert "brief" not in out  # the user has no brief: formats are described where they are needed


def test_simulate_list_names_every_case_and_marks_the_paper_tables(capsys):
    from thsa_verify.verification.evidence.cases import load_cases

    assert cli.main(["simulate", "--list"]) == 0
    out = capsys.readouterr().out
    ids = [line.split()[0] for line in out.splitlines()]
    assert ids == sorted(load_cases())
    assert "paper-5.2-triangular-speed" in out and "[Table 4]" in out


def test_simulate_prints_each_index_with_unit_meaning_and_the_papers_values(capsys):
    assert cli.main(["simulate", "paper-5.2-triangular-speed"]) == 0
    out = capsys.readouterr().out
    assert "paper sim" in out and "paper exp" in out and "Table 4" in out
    row = next(line for line in out.splitlines() if line.strip().startswith("I_mo_A"))
    assert "-4.98" in row and "-4.5" in row and " A " in row and "opposing" in row
    assert cli.main(["simulate", "paper-5.2-triangular-speed", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["paper"]["paper sim"]["I_mo_A"] == -4.98
    assert cli.main(["simulate", "paper-5.2-triangular-speed", "--set", "noback.mu_s=0.006"]) == 0
    assert "paper sim" not in capsys.readouterr().out  # the paper's values are for the shipped model only


def test_run_says_it_prepares_the_simulator_and_keeps_it_out_of_case_times(monkeypatch):
    from thsa_verify.verification.evidence import case_run, runner

    calls = []
    monkeypatch.setattr(case_run, "simulator_cached", lambda: False)
    monkeypatch.setattr(case_run, "warm_up", lambda: calls.append("warm") or 12.5)
    lines: list[str] = []
    took = runner.prepare_simulator(lines.append)
    assert took == 12.5 and calls == ["warm"]
    assert lines[0].startswith("compiling the simulator (first run only, about 20-60 s")
    assert "12.5 s" in lines[1] and "not counted" in lines[1]
