"""The adaptive solver (model/adaptive.py) against the fixed-step kernel at dt/8 on short scenarios (issue 14).

Each scenario is cut short so the whole file stays within its budget; the agreement items are the issue's:
paper indexes within 0.5 %, switching clocks within 1 ms, ratchet and fault events identical,
post-freeze drift and hold drift unchanged. A solver that stepped over a switch, skipped or repeated an
EMCU sample, let a stuck contact creep or extrapolated across a stick/slip change fails them.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from thsa_verify.model.params import DEFAULT_SOLVER, ConfigError, load_config
from thsa_verify.model.simulator import simulate, solver_of
from thsa_verify.verification.evidence.case_run import case_config
from thsa_verify.verification.evidence.cases import load_case
from thsa_verify.verification.evidence.metrics import paper_indexes


def _pair(case_id, t_end=None):
    case = load_case(case_id)
    cfg = case_config(case)
    sc = case.scenario if t_end is None else replace(case.scenario, duration_s=t_end)
    dt = cfg.solver["dt"].si
    return case, simulate(cfg, sc, dt=dt / 8, solver="fixed"), simulate(cfg, sc, solver="adaptive")


def _kinds(res):
    return [(round(t, 4), name) for t, name, _v in res.events]


def test_paper_5_1_window_agrees_with_dt8():
    # 0-2.5 s of 5.1: the reversal of the load, the lower ratchet engaging behind its clearance (t_fb_l ~ 1.127 s).
    case, ref, ada = _pair("paper-5.1-triangular-load", 2.5)
    a, b = paper_indexes(ref, case.amplitude_mm_s), paper_indexes(ada, case.amplitude_mm_s)
    assert a["I_ma_A"] is not None and a["E_vmax_pct"] is not None
    for k in ("I_mo_A", "I_ma_A", "E_vmax_pct"):
        assert (a[k] is None) == (b[k] is None), k
        if a[k] is not None:
            assert b[k] == pytest.approx(a[k], rel=5e-3), k
    assert abs(a["E_vmean_pct"] - b["E_vmean_pct"]) < 0.01
    for k in ("t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s"):
        assert (a[k] is None) == (b[k] is None), k
        if a[k] is not None:
            assert abs(a[k] - b[k]) <= 1e-3 + 1e-9, k
    assert a["t_fb_l_s"] is not None
    assert [e[1] for e in ref.events] == [e[1] for e in ada.events]
    # fewer steps than the dt/8 reference; multirate: mechanics steps cross EMCU samples and log rows, while
    # the EMCU ticked at every one of the 25001 samples of 0..2.5 s exactly once
    assert ada.solver["accepted steps"] < 2.5 / (ref.dt) / 4
    assert 1e-3 < ada.solver["largest step (s)"] <= 1e-2 + 1e-15
    assert ada.solver["EMCU samples ticked"] == 25001
    assert np.array_equal(ada.t, ref.t)
    # the rows inside a step (interpolated) read as the reference's, at least twice as closely as the fixed
    # kernel's at its own step do (the worst row of each is the load-path knock at 1.988 s)
    fixed = simulate(case_config(case), replace(case.scenario, duration_s=2.5), solver="fixed")
    for ch in ("trim_speed_mm_s", "motor_current_A", "primary_path_force_N"):
        off_ada = np.max(np.abs(ada[ch] - ref[ch]))
        off_fixed = np.max(np.abs(fixed[ch] - ref[ch]))
        assert off_ada < 0.5 * off_fixed, (ch, off_ada, off_fixed)


def test_jam_detection_and_freeze_agree_with_dt8():
    # paper-5.3-jam (6 s): stop at 3.5 s, jam monitor, both POBs, frozen drive.
    _case, ref, ada = _pair("paper-5.3-jam")
    assert [e[1] for e in ref.events] == [e[1] for e in ada.events]
    for (t1, n1, _), (t2, n2, _) in zip(ref.events, ada.events):
        assert abs(t1 - t2) <= 1e-3 + 1e-9, (n1, t1, t2)
    assert ada.summary["det_time"] == pytest.approx(ref.summary["det_time"], abs=1e-4 + 1e-9)
    # the POBs engage at an EMCU sample inside a mechanics step: the step is cut there, as the kernel switches
    assert ada.summary["brake1_time"] == pytest.approx(ref.summary["brake1_time"], abs=1e-4 + 1e-9)
    assert ada.summary["brake2_time"] == pytest.approx(ref.summary["brake2_time"], abs=1e-4 + 1e-9)
    assert ada.summary["monitor"] == ref.summary["monitor"] == 1.0
    assert ada.summary["frozen"] == ref.summary["frozen"] == 1.0
    # post-freeze drift: sub-micrometre in both, the same to 0.05 um
    assert abs(ada.summary["post_freeze_drift"] - ref.summary["post_freeze_drift"]) < 5e-8
    assert ada.summary["slip_total"] == pytest.approx(ref.summary["slip_total"], rel=0.02)
    # the held motor's sliding mode (gear efficiency switching at w_m = 0) is taken exactly: the motor stands
    # still (the kernels chatter about 0 with an amplitude that shrinks with the step) and does not set the steps
    held = ada.t > ada.summary["brake2_time"] + 0.1
    assert np.all(ada["motor_speed_rpm"][held] == 0.0)
    assert np.max(np.abs(ref["motor_speed_rpm"][held])) < 0.2
    assert ada.solver["accepted steps"] < 150_000


def test_hold_under_limit_load_does_not_creep():
    # Motor unpowered, brakes released, tension limit load: the no-back holds by exact stick.
    _case, ref, ada = _pair("hold-tension-limit-load", 3.0)
    drift_ref = np.ptp(ref["nut_position_mm"])
    drift_ada = np.ptp(ada["nut_position_mm"])
    assert abs(drift_ada - drift_ref) < 1e-3          # mm: the same hold drift to 1 um
    tail = ada["nut_position_mm"][ada.t > 2.0]
    assert np.ptp(tail) < 1e-6                           # mm: no creep once the load is held
    assert _kinds(ada) == _kinds(ref)


def test_solver_method_from_the_configuration(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("inherits: full\nsolver:\n  method: {value: fixed, source: \"assumed: the reference kernel\"}\n")
    cfg = load_config(f)
    assert cfg.solver_method == "fixed" and solver_of(cfg) == "fixed"
    assert cfg.fingerprint() != load_config("full").fingerprint()   # evidence of one solver is not the other's
    assert cfg.copy().solver_method == "fixed"
    # the default is named in the fingerprint too: the same numbers as naming it, a change of it not the same evidence
    same = tmp_path / "same.yaml"
    same.write_text(f"inherits: full\nsolver:\n  method: {{value: {DEFAULT_SOLVER}, source: x}}\n")
    assert load_config(same).fingerprint() == load_config("full").fingerprint()
    assert solver_of(load_config("full")) == DEFAULT_SOLVER == "adaptive"
    bad = tmp_path / "bad.yaml"
    bad.write_text("inherits: full\nsolver:\n  method: {value: adaptiv, source: x}\n")
    with pytest.raises(ConfigError, match=r"bad.yaml:3.*solver.method.value.*unknown solver 'adaptiv'.*did you mean 'adaptive'"):
        load_config(bad)


def test_trace_records_every_accepted_step():
    # integrate's trace (tools and the closing notes read where the steps go from it): one row per accepted
    # step, contiguous in time, covering the run; its setter and weighed errors consistent with the counts
    from thsa_verify.model import adaptive, layout as L
    from thsa_verify.model.profiles import sample
    from thsa_verify.model.simulator import build_parameters, fault_array, initial_state
    case = load_case("paper-5.1-triangular-load")
    sc = replace(case.scenario, duration_s=2.0)
    p, _ = build_parameters(case_config(case), None, sc.drive, sc.brakes_engaged, sc.monitors)
    dt, dt_ctrl = float(p["run"]["dt"]), float(p["control"]["dt_ctrl"])
    t_ctrl = np.arange(int(round(sc.duration_s / dt_ctrl)) + 1) * dt_ctrl
    cmd, load = sample(sc.command, t_ctrl, 1e-3, sc.duration_s), sample(sc.load, t_ctrl, 1.0, sc.duration_s)
    x0 = initial_state(p, float(load[0]), sc.initial_gap_fraction)
    n_steps = int(round(sc.duration_s / dt))
    log = np.zeros(n_steps // int(p["run"]["log_every"]) + 1, L.CHANNEL_DTYPE)
    trace = np.zeros((20000, 4 + len(L.STATE)))
    status, counts, _modes = adaptive.integrate(p, x0, cmd, load, fault_array(sc, x0), n_steps, log,
                                                np.zeros((L.MAX_EVENTS, 3)), np.zeros(1, L.SUMMARY_DTYPE)[0],
                                                trace=trace)
    assert status == 0
    n = int(counts["accepted steps"])
    tr = trace[:n]
    assert np.all(trace[n:] == 0.0)
    assert tr[0, 0] == 0.0 and np.allclose(tr[1:, 0], tr[:-1, 0] + tr[:-1, 1], rtol=0, atol=1e-12)
    assert tr[-1, 0] + tr[-1, 1] == pytest.approx(sc.duration_s, abs=1e-12)
    setters = tr[:, 2].astype(int)
    by = counts["error set by"]
    for j, name in enumerate(adaptive.ERROR_COORDINATES):
        assert np.sum(setters == j) == by.get(name, 0), name
    assert np.sum(setters == -1) == counts["switches located at h_min"]
    ok = setters >= 0
    worst = tr[ok, 4 + setters[ok]]
    assert np.all(worst == tr[ok, 4:].max(axis=1))            # the setter is the largest weighed error
    # an accepted step is within tolerance, or at the smallest step (dt/8), where nothing smaller is tried
    assert np.all((worst <= 1.0 + 1e-12) | (tr[ok, 1] < 1.5 * dt / 8))
    assert np.sum(worst <= 1.0 + 1e-12) > 0.9 * np.sum(ok)


def test_the_damping_test_reads_the_kernels_damping():
    # THSA-PER-003's sinusoidal load test: c_eq is the primary path's energy per cycle over pi omega X^2 from
    # the 1 ms log rows, F_lp = k x + c v evaluated on each row's state. Rows inside a step take the speeds
    # as the derivative of the positions' cubic: interpolated linearly, the speeds lagged the positions'
    # derivative and c_eq read 0.19 % low (79 727 against 79 880 N*s/m), the margin's third digit
    from thsa_verify.verification.evidence.case_run import load_path_damping

    case = load_case("load-path-damping-test")
    cfg = case_config(case)
    load = case.raw.get("load")
    fixed = load_path_damping(simulate(cfg, case.scenario, solver="fixed"), load)
    adaptive = load_path_damping(simulate(cfg, case.scenario, solver="adaptive"), load)
    assert adaptive == pytest.approx(fixed, rel=5e-4)
