"""`verify simulate`: the JSON interface, the measured-data CSV, the plot, and clean input errors."""
import csv
import json

import pytest

from thsa_verify.verification.cli.app import main


def run(capsys, *argv):
    status = main(list(argv))
    out = capsys.readouterr()
    return status, out.out, out.err


def test_json_has_the_indexes_and_the_simulation_wall_time(capsys):
    status, out, _ = run(capsys, "simulate", "paper-5.2-triangular-speed", "--json", "--dt", "5e-5")
    data = json.loads(out)
    assert status == 0
    assert set(data["indexes"]) == {"I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s"}
    assert data["indexes"]["t_bf_u_s"] is None           # the upper ratchet never blocks under 29 kN tension
    assert data["sim_time_s"] == 24.5 and 0 < data["wall_s"] < data["sim_time_s"]
    assert data["case"] == "paper-5.2-triangular-speed" and data["config"] == "full"


def test_fault_cases_add_the_faults_object(capsys):
    status, out, _ = run(capsys, "simulate", "paper-5.3-jam", "--json", "--dt", "5e-5")
    faults = json.loads(out)["faults"]
    assert faults["detected"] is True and faults["frozen"] is True and faults["monitor"] == "jam"
    assert faults["injected"][0]["kind"] == "external_jam" and faults["injected"][0]["time_s"] == 3.5
    assert faults["post_freeze_drift_mm"] < 0.1


def test_csv_is_in_the_measured_data_format_and_plot_is_written(capsys, tmp_path):
    csv_path, png = tmp_path / "run.csv", tmp_path / "fig.png"
    status, _, _ = run(capsys, "simulate", "track-up-tension", "--csv", str(csv_path), "--plot", str(png), "--dt", "5e-5")
    assert status == 0 and png.stat().st_size > 10000
    lines = csv_path.read_text().splitlines()
    meta = [ln for ln in lines if ln.startswith("#")]
    assert any(ln.startswith("# case: track-up-tension") for ln in meta)
    rows = list(csv.DictReader(ln for ln in lines if not ln.startswith("#")))
    assert {"time_s", "speed_cmd_mm_s", "load_force_N", "trim_speed_mm_s", "motor_current_A"} <= set(rows[0])
    assert len(rows) == 6001 and float(rows[-1]["time_s"]) == pytest.approx(6.0)
    assert float(rows[3000]["speed_cmd_mm_s"]) == pytest.approx(15.0)


@pytest.mark.parametrize("argv,needle", [
    (["simulate", "no-such-case"], "unknown case 'no-such-case'"),
    (["simulate", "paper-5.1-triangular-load", "--set", "noback.no_such_param=1"], "unknown parameter"),
    (["simulate", "paper-5.1-triangular-load", "--set", "noback.mu_s=abc"], "is not a number"),
    (["simulate", "paper-5.1-triangular-load", "--set", "noback.mu_s"], "expected KEY=VALUE"),
    (["simulate", "paper-5.1-triangular-load", "--with", "gear_backlash:backlash=1"], "has no parameter"),
    (["simulate"], "give a case id or --case FILE"),
    (["simulate", "paper-5.1-triangular-load", "--config", "nope"], "unknown configuration 'nope'"),
])
def test_bad_input_is_one_clear_error_with_exit_status_2(capsys, argv, needle):
    status, out, err = run(capsys, *argv)
    assert status == 2 and needle in err and "Traceback" not in err + out


def test_malformed_case_file_names_the_file_and_line(capsys, tmp_path):
    bad = tmp_path / "broken.yaml"
    bad.write_text("id: broken\nduration_s: [unclosed\n")
    status, _, err = run(capsys, "simulate", "--case", str(bad))
    assert status == 2 and "broken.yaml:" in err
    bad.write_text("id: x\ntitle: x\nkind: simulation\nverifies: []\nduration_s: 5\ncommand: {shape: trapezoid, amplitude: 1}\nload: {shape: constant, value: 0}\n")
    status, _, err = run(capsys, "simulate", "--case", str(bad))
    assert status == 2 and "command.accel" in err and "broken.yaml" in err
