"""The model under test as an FMU: our THSA model exported with pythonfmu, driven back through FMPy.

The FMU is exported once for the module; a few short scenarios go through it.
"""
from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

import fmpy  # noqa: E402,F401  (the test extra installs FMPy and pythonfmu: a missing one is an error, not a skip)
import pythonfmu  # noqa: E402,F401

from thsa_verify.model.params import resolve  # noqa: E402
from thsa_verify.model.scenario import Fault, Scenario  # noqa: E402
from thsa_verify.model.simulator import simulate  # noqa: E402
from thsa_verify.verification.cli.app import main  # noqa: E402
from thsa_verify.verification.evidence.case_run import run_case  # noqa: E402
from thsa_verify.verification.evidence.cases import parse_case  # noqa: E402
from thsa_verify.verification.model_under_test import model as mut  # noqa: E402
from thsa_verify.verification.model_under_test.fmu import FMUError, FMUModel  # noqa: E402
from thsa_verify.verification.model_under_test.model import NotApplicable  # noqa: E402


# A short jam scenario that moves, switches a ratchet, detects, brakes and freezes within 0.6 s.
JAM = Scenario(duration_s=0.9, command={"shape": "trapezoid", "amplitude": 15.0, "accel": 60.0, "start_s": 0.05},
               load={"shape": "constant", "value": 15000.0}, faults=(Fault("external_jam", 0.25),))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    assert main(["export", "--fmu", str(d / "thsa.fmu")]) == 0
    return d / "thsa.fmu"


@pytest.fixture(autouse=True)
def native_afterwards():
    yield
    mut.activate(None)  # the next test's run_case sees the built-in model again


def _map(exported: Path, tmp: Path, edit) -> Path:
    m = yaml.safe_load(exported.with_suffix(".map.yaml").read_text())
    edit(m)
    m["fmu"] = str(exported)
    p = tmp / "map.yaml"
    p.write_text(yaml.safe_dump(m, sort_keys=False))
    return p


def test_the_exported_fmu_is_a_valid_fmi2_co_simulation_fmu_with_units_and_initial_unknowns(exported):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(exported)) == []
    md = read_model_description(str(exported))
    assert md.fmiVersion == "2.0" and md.coSimulation is not None and md.modelExchange is None
    v = {x.name: x for x in md.modelVariables}
    assert v["speed_cmd"].causality == v["load_force"].causality == "input"
    assert (v["speed_cmd"].unit, v["load_force"].unit) == ("mm/s", "N")
    assert v["trim_speed_mm_s"].causality == "output" and v["motor_speed_rpm"].unit == "r/min"
    outputs = {x.name for x in md.modelVariables if x.causality == "output"}
    assert {u.variable.name for u in md.initialUnknowns} == outputs
    cfg = resolve("full")
    for key, p in cfg.params.items():  # every parameter of the parameter file, with its value and unit
        assert v[key].causality == "parameter" and v[key].unit == p.unit and float(v[key].start) == p.value


def test_the_stepped_kernel_in_an_fmu_at_the_emcu_period_is_the_native_run_bit_for_bit(exported, tmp_path):
    """At a communication step of one EMCU period the FMU sees exactly the samples the kernel would."""
    cfg = resolve("full")
    path = _map(exported, tmp_path, lambda m: m.update(communication_step_s=1e-4))
    model = FMUModel.open(path)
    sc = replace(JAM, duration_s=0.6)
    nat, fmu = simulate(cfg, sc, solver="fixed"), model.simulate(cfg, sc)   # the FMU steps the kernel
    assert np.allclose(fmu.t, nat.t, rtol=0, atol=1e-12)  # k * 1e-3 s here, step * 2e-5 s in the kernel
    for name, series in nat.channels.items():
        if name != "t":
            assert np.array_equal(series, fmu.channels[name]), name
    for name, value in nat.summary.items():
        if name in fmu.summary and name not in ("x_freeze",):
            assert value == fmu.summary[name], name
    assert nat.summary["det_time"] > 0  # the jam was detected inside the window


def test_a_one_millisecond_step_holds_the_inputs_and_stays_within_the_stated_tolerance(exported):
    cfg = resolve("full")
    model = FMUModel.open(exported)
    nat, fmu = simulate(cfg, JAM, solver="fixed"), model.simulate(cfg, JAM)
    assert np.allclose(nat.t, fmu.t, rtol=0, atol=1e-12)
    # Tolerance (closing note): inputs held over 1 ms instead of sampled every 0.1 ms shift the
    # command by at most a_cmd * 1 ms; the detection clock keeps the EMCU resolution.
    assert np.max(np.abs(nat["trim_speed_mm_s"] - fmu["trim_speed_mm_s"])) < 0.1
    assert abs(nat.summary["det_time"] - fmu.summary["det_time"]) <= 1e-3
    assert nat.summary["monitor"] == fmu.summary["monitor"] == 1
    assert [e[1] for e in nat.events if e[1].endswith(("blocked", "free"))] == \
           [e[1] for e in fmu.events if e[1].endswith(("blocked", "free"))]


def test_verify_run_on_the_exported_fmu_gives_the_native_verdicts(exported, tmp_path, capsys):
    only = ["--only", "THSA-SAF-003", "--no-explore", "--jobs", "1"]  # two 11 s holds under limit load, brakes engaged
    assert main(["run", *only, "--out", str(tmp_path / "native")]) == 0  # the shipped SAF-003 passes
    assert main(["run", *only, "--model", str(exported), "--out", str(tmp_path / "fmu")]) == 0
    out = capsys.readouterr().out
    assert "model under test: thsa.fmu" in out
    nat = json.loads((tmp_path / "native" / "results.json").read_text())
    fmu = json.loads((tmp_path / "fmu" / "results.json").read_text())
    ident = fmu["model_under_test"]
    assert ident["kind"] == "fmu" and ident["fmi_version"] == "2.0" and ident["generation_tool"].startswith("PythonFMU")
    assert re.fullmatch(r"[0-9a-f]{64}", ident["sha256"]) and ident["guid"]
    assert nat["model_under_test"]["kind"] == "native"
    a = {r["id"]: r for r in nat["requirements"]}
    b = {r["id"]: r for r in fmu["requirements"]}
    assert a.keys() == b.keys()
    for rid in a:
        assert a[rid]["status"] == b[rid]["status"], rid
        if a[rid]["margin"] is not None:
            assert b[rid]["margin"] == pytest.approx(a[rid]["margin"], abs=0.02), rid
    assert "thsa.fmu" in (tmp_path / "fmu" / "traceability.html").read_text()


def test_a_misspelled_variable_in_the_model_map_is_one_clear_error_with_exit_status_2(exported, tmp_path, capsys):
    path = _map(exported, tmp_path, lambda m: m["channels"]["trim_speed_mm_s"].update(variable="trim_sped_mm_s"))
    code = main(["simulate", "track-up-tension", "--model", str(exported), "--model-map", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if "trim_sped_mm_s" in t) - 1
    assert f"{path}:{line}: field 'channels.trim_speed_mm_s.variable'" in err
    assert "'trim_sped_mm_s' is not in the model description of thsa.fmu (did you mean 'trim_speed_mm_s'?)" in err


def test_a_unit_the_fmu_does_not_declare_is_a_unit_mismatch(exported, tmp_path):
    path = _map(exported, tmp_path, lambda m: m["channels"]["trim_speed_mm_s"].update(unit="m/s"))
    with pytest.raises(FMUError, match=r"unit mismatch: the FMU declares 'trim_speed_mm_s' in 'mm/s', the map says 'm/s'"):
        FMUModel.open(path)
    path = _map(exported, tmp_path, lambda m: m["inputs"]["load_force_N"].update(unit="rpm"))
    with pytest.raises(Exception, match=r"unit mismatch: 'rpm' cannot express load_force_N \(unit N\)"):
        FMUModel.open(path)


def test_an_error_status_of_the_fmu_is_one_message_with_its_log(exported, tmp_path, capsys):
    # 3e-5 s is no whole number of EMCU periods: the slave refuses the step with an error status.
    path = _map(exported, tmp_path, lambda m: m.update(communication_step_s=3e-5, output_interval_s=3e-5))
    code = main(["simulate", "track-up-tension", "--model", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "fmi2DoStep returned status" in err and "at t = 0 s" in err
    assert "FMU log:" in err and "not a whole number of EMCU periods" in err


def test_a_file_that_is_no_fmu_fails_to_load_with_exit_status_2(tmp_path, capsys):
    bad = tmp_path / "broken.fmu"
    bad.write_text("not a zip archive")
    assert main(["simulate", "track-up-tension", "--model", str(bad)]) == 2
    assert "broken.fmu: the FMU fails to load" in capsys.readouterr().err
    for cmd in (["explore", "--model", str(tmp_path / "missing.fmu")], ["campaign", "tolerances", "--model", str(bad)]):
        assert main(cmd) == 2


def _case(raw) -> object:
    base = {"id": "t", "title": "t", "kind": "simulation", "verifies": [], "duration_s": 0.9,
            "command": JAM.command, "load": JAM.load}
    base.update(raw)
    return parse_case(base, Path("<test>"))


def test_a_model_without_a_channel_or_a_fault_gives_not_applicable_never_pass(exported, tmp_path):
    from thsa_verify.verification.evidence.evaluate import NOT_APPLICABLE
    from thsa_verify.verification.evidence.runner import outcome_from_run, run_one

    def strip(m):
        for c in ("frozen", "motor_current_A", "ratchet_lower_blocked"):
            del m["channels"][c]
        for f in ("frozen", "det_time", "peak_cur"):
            del m["figures"][f]
        del m["faults"]["internal_jam"]
        m["channels"]["trim_speed_mm_s"]["sign"] = -1  # the FMU counts trim down positive
    mut.activate(_map(exported, tmp_path, strip))
    run = run_case(_case({"faults": [{"kind": "external_jam", "time_s": 0.25}]}))
    na = run.not_applicable
    for metric in ("E_vmax_pct", "I_ma_A", "t_bf_l_s", "detected", "detection_time_s", "peak_motor_current_A", "frozen"):
        assert metric in na and metric not in run.metrics, metric
    assert "channel 'frozen'" in na["E_vmax_pct"] and "figure 'det_time'" in na["detected"]
    assert "max_hold_drift_um" in run.metrics and "peak_motor_torque_Nm" in run.metrics
    nat = simulate(resolve("full"), replace(JAM, faults=(Fault("external_jam", 0.25),)), solver="fixed")  # the FMU's kernel
    assert np.allclose(run.result["trim_speed_mm_s"], -nat["trim_speed_mm_s"], atol=0.1)  # sign converted
    oc = outcome_from_run(_case({}), run)
    assert oc.not_applicable == na
    jam = _case({"faults": [{"kind": "internal_jam", "time_s": 0.3, "friction_force_N": 5000}]})
    with pytest.raises(NotApplicable, match="supports no internal_jam fault"):
        run_case(jam)
    assert run_one(run_case, jam).status == NOT_APPLICABLE


def test_a_criterion_on_a_metric_the_model_lacks_is_not_applicable_and_its_requirement_does_not_pass():
    from thsa_verify.verification.evidence.evaluate import NOT_APPLICABLE, PASS, SEVERITY, CaseOutcome, _own_verdicts, worst
    from thsa_verify.verification.requirements.items import Criterion

    class Req:
        id = "R"
        criteria = [Criterion("E_vmax_pct", "<=", 40.0, "%", ()), Criterion("max_hold_drift_um", "<=", 50.0, "um", ())]
        verified_by = ("c",)

    oc = CaseOutcome("c", "ran", metrics={"max_hold_drift_um": 1.0},
                     not_applicable={"E_vmax_pct": "thsa.fmu gives no channel 'frozen'"})
    vs = _own_verdicts(Req, {"c": oc}, {}, "stamp")
    st = {v.criterion.metric: v for v in vs}
    assert st["max_hold_drift_um"].status == PASS
    assert st["E_vmax_pct"].status == NOT_APPLICABLE and "gives no channel 'frozen'" in st["E_vmax_pct"].reason
    assert worst(v.status for v in vs) == NOT_APPLICABLE and SEVERITY[NOT_APPLICABLE] > SEVERITY[PASS]
