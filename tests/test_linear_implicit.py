"""The mechanics step with every spring and damper implicit (model/linear_implicit.py, issue 14).

Each test drives the step alone, without the adaptive solver's error control, so what it shows is the
step's own: at 100 times the kernel's step it follows the fixed kernel (where the kernel's own plant
step at the same length is far off: the test exercises the implicit couplings, not a step the explicit one
could take as well); a stuck contact under load does not creep at any step; the held motor's sliding mode
keeps the shaft exactly still; the modes read from a state agree with those the step reports from it; a
slipping torque limiter's mesh deflection relaxes by backward Euler; a released brake reports no stick-slip.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from thsa_verify.model import layout as L
from thsa_verify.model.adaptive import plant_step
from thsa_verify.model.drivetrain import run_chunk
from thsa_verify.model.linear_implicit import STATE_MODE_BITS, implicit_step, state_mode, work_array
from thsa_verify.model.profiles import sample
from thsa_verify.model.simulator import build_parameters, fault_array, initial_state
from thsa_verify.verification.evidence.case_run import case_config
from thsa_verify.verification.evidence.cases import load_case


def _kernel_at(case_id, t_stop, drive=True, brakes=False):
    """The fixed kernel's records (parameters, state, controller, faults, memo) at ``t_stop`` of a case."""
    case = load_case(case_id)
    cfg = case_config(case)
    sc = case.scenario
    p, _ = build_parameters(cfg, None, drive, brakes, sc.monitors)
    own = np.zeros(1, L.PARAMETER_DTYPE)
    own[0] = p
    p = own[0]
    dt, dt_ctrl = float(p["run"]["dt"]), float(p["control"]["dt_ctrl"])
    t_ctrl = np.arange(int(round(sc.duration_s / dt_ctrl)) + 1) * dt_ctrl
    cmd = sample(sc.command, t_ctrl, 1e-3, sc.duration_s)
    load = sample(sc.load, t_ctrl, 1.0, sc.duration_s)
    x0 = initial_state(p, float(load[0]), sc.initial_gap_fraction)
    rec = dict(p=p, cmd=cmd, load=load, faults=fault_array(sc, x0), state=np.array([x0], L.STATE_DTYPE)[0],
               ctl=np.zeros(1, L.CONTROLLER_DTYPE)[0], fx=np.zeros(1, L.FAULT_EFFECTS_DTYPE)[0],
               memo=np.zeros(1, L.MEMO_DTYPE)[0], summary=np.zeros(1, L.SUMMARY_DTYPE)[0])
    rec["active"] = np.zeros(rec["faults"].shape[0], dtype=np.bool_)
    n = int(round(t_stop / dt))
    _run(rec, 0, n, resume=False)
    rec["step"] = n
    return rec


def _run(rec, step0, n, resume=True):
    log = np.zeros(n // int(rec["p"]["run"]["log_every"]) + 2, L.CHANNEL_DTYPE)
    events = np.zeros((L.MAX_EVENTS, 3))
    k0 = step0 // int(rec["p"]["derived"]["ctrl_every"])
    status = run_chunk(rec["p"], rec["state"], rec["ctl"], rec["fx"], rec["active"], rec["memo"], resume,
                       rec["cmd"][k0:], rec["load"][k0:], rec["faults"], step0, n, False, log, events, rec["summary"])
    assert status == 0


def _implicit(rec, h, n, T_em=0.0, F_L=None):
    """``n`` implicit steps of ``h`` from the records' state (a copy); returns (state, memo, modes, T_em used)."""
    p = np.array([rec["p"]])[0]
    p["run"]["dt"] = h
    s = np.array([rec["state"]], L.STATE_DTYPE)[0]
    m = np.array([rec["memo"]], L.MEMO_DTYPE)[0]
    fig = np.zeros(1, L.SUMMARY_DTYPE)[0]
    W = work_array()
    F_L = rec["ctl"]["F_L"] if F_L is None else F_L
    modes = []
    for _ in range(n):
        mode, _tu, _tl = implicit_step(p, rec["ctl"], rec["fx"], s, m, fig, T_em, F_L, W)
        modes.append(mode)
    return s, m, modes


def test_steps_of_100_kernel_steps_follow_the_kernel():
    # 5.2 at 5 s: the actuator moving at speed under its 29 kN load; the inverter is switched off and the
    # drive train runs on (disks, pawls, ball contacts, mesh, load path all in play) for 40 ms.
    rec = _kernel_at("paper-5.2-triangular-speed", 5.0)
    assert abs(rec["state"]["w_m"]) > 100.0
    x_start = float(rec["state"]["x_n"])
    h = 100 * float(rec["p"]["run"]["dt"])             # 2 ms
    n = 20
    s, _m, _modes = _implicit(rec, h, n)
    # the kernel's own plant step at the same length, from the same state
    p = np.array([rec["p"]])[0]
    p["run"]["dt"] = h
    se = np.array([rec["state"]], L.STATE_DTYPE)[0]
    me = np.array([rec["memo"]], L.MEMO_DTYPE)[0]
    row = np.zeros(1, L.CHANNEL_DTYPE)[0]
    fig = np.zeros(1, L.SUMMARY_DTYPE)[0]
    for _ in range(n):
        plant_step(p, rec["ctl"], rec["fx"], se, me, fig, row, False, False, 0.0, rec["ctl"]["F_L"])
    rec["p"]["run"]["drive_on"] = 0.0                  # the kernel with the inverter off: no current, no torque
    _run(rec, rec["step"], 100 * n)
    ref = rec["state"]
    travel = ref["x_n"] - x_start
    assert abs(travel) > 1e-4                           # it moved 0.1 mm or more
    assert s["x_n"] - x_start == pytest.approx(travel, rel=0.025)
    assert s["w_m"] == pytest.approx(ref["w_m"], rel=0.01)
    # the explicit springs at 2 ms are off by a fifth or more (or diverge): the implicit couplings do the work
    explicit = se["x_n"] - x_start
    assert not (math.isfinite(explicit) and abs(explicit - travel) < 0.2 * abs(travel))


def test_a_held_load_does_not_creep_at_any_step():
    # unpowered, both POBs engaged, the tension limit load held by the lower ratchet: a fixed point of the step
    rec = _kernel_at("hold-tension-limit-load", 1.0, drive=False, brakes=True)
    x0 = float(rec["state"]["x_n"])
    for h in (1e-4, 1e-3, 1e-2):
        s, _m, _modes = _implicit(rec, h, 200)
        assert abs(s["x_n"] - x0) < 1e-9, h           # m: under a nanometre after 200 steps of 10 ms
        assert s["w_m"] == 0.0 or abs(s["w_m"]) < 1e-9


def test_held_motor_stays_exactly_still_in_the_sliding_mode():
    # the jam case after both POBs engaged: the motor torque lies between the efficiency's two branches,
    # so the shaft is in the sliding mode of the power-flow switch and stands still exactly
    rec = _kernel_at("paper-5.3-jam", 5.0)
    assert rec["ctl"]["b1"] and rec["ctl"]["b2"]
    s, _m, _modes = _implicit(rec, 1e-3, 50)
    assert s["w_m"] == 0.0


def test_state_mode_is_the_mode_the_step_reports_from_that_state():
    # held by the POBs and the no-back, the load swept from +5 kN to -5 kN: the screw crosses the load path's
    # dead zone (eq. 7: disk springs unloading, the no-back contacts opening and closing, the pawls)
    rec = _kernel_at("hold-tension-limit-load", 0.5, drive=False, brakes=True)
    p = np.array([rec["p"]])[0]
    p["run"]["dt"] = 5e-4
    s = np.array([rec["state"]], L.STATE_DTYPE)[0]
    m = np.array([rec["memo"]], L.MEMO_DTYPE)[0]
    fig = np.zeros(1, L.SUMMARY_DTYPE)[0]
    W = work_array()
    seen = set()
    for k in range(400):
        F_L = 5000.0 - 10000.0 * k / 399
        predicted = state_mode(p, rec["fx"], s, m)
        mode, _tu, _tl = implicit_step(p, rec["ctl"], rec["fx"], s, m, fig, 0.0, F_L, W)
        assert predicted == mode & STATE_MODE_BITS, k
        seen.add(predicted)
    assert len(seen) >= 3                               # contacts switched on the way


def test_a_slipping_torque_limiter_relaxes_its_mesh_deflection_by_backward_euler():
    # the jam at 3.79 s: the motor drives into the stopped screw and the torque limiter slips. Over a step of
    # 1 ms (50 kernel steps, over half the relaxation's time constant d_g / k_g = 1.7 ms) the mesh deflection
    # delta = th_m / i - th_s - phi moves by backward Euler towards T_tl / k_g (the end speeds cancel), which an
    # explicit slip rate (the start's) would miss by h (rate+ - rate) while the motor accelerates
    rec = _kernel_at("paper-5.3-jam", 3.79)
    assert not rec["memo"]["tl_stuck"]
    p = rec["p"]
    i_g, k_g, d_g, T_tl = (float(p["gearbox"][k]) for k in ("i", "k_g", "d_g", "T_tl"))
    s0 = rec["state"]
    delta0 = s0["th_m"] / i_g - s0["th_s"] - s0["phi"]
    h = 1e-3
    s, m, _modes = _implicit(rec, h, 1, T_em=float(p["motor"]["k_t"]) * float(s0["cur"]))
    assert not m["tl_stuck"]
    c = math.copysign(float(p["derived"]["half_backlash_g"]), delta0)
    T = math.copysign(T_tl, delta0)
    expected = (delta0 + h * (k_g * c + T) / d_g) / (1.0 + h * k_g / d_g)
    delta1 = s["th_m"] / i_g - s["th_s"] - s["phi"]
    assert delta1 == pytest.approx(expected, rel=0.0, abs=1e-12)
    # the start's slip rate on the same end positions: off by h (rate+ - rate), a thousand times the tolerance
    rate0 = s0["w_m"] / i_g - s0["w_s"]
    phi_explicit = s0["phi"] + h * (k_g * (delta0 - c) + d_g * rate0 - T) / d_g
    assert abs((s["th_m"] / i_g - s["th_s"] - phi_explicit) - expected) > 1e-9


def test_a_released_brake_reports_no_stick_slip_mode():
    # released POBs have no friction: their bristle's stuck flag follows the motor speed's sign with no force,
    # and reported as a mode its flips rejected steps. Applied, the flag is a real stick-slip and is reported
    # (the jam case before its command starts: the speed loop holds the motor at rest, its speed at round-off)
    rec = _kernel_at("paper-5.3-jam", 0.5)
    assert not rec["ctl"]["b1"] and not rec["ctl"]["b2"] and abs(rec["state"]["w_m"]) < 1.0
    _s, _m, modes = _implicit(rec, 1e-4, 200, T_em=float(rec["p"]["motor"]["k_t"]) * float(rec["state"]["cur"]))
    assert all(not (mode >> 4) & 1 for mode in modes)
    held = _kernel_at("hold-tension-limit-load", 1.0, drive=False, brakes=True)
    _s, _m, modes = _implicit(held, 1e-3, 5)
    assert all((mode >> 4) & 1 and (mode >> 18) & 1 for mode in modes)
