"""Numerics: step convergence, divergence errors, determinism, the fault machinery's neutrality."""
import numpy as np
import pytest

from thsa_verify.model.params import resolve
from thsa_verify.model.scenario import Fault, Scenario
from thsa_verify.model.simulator import SimulationDiverged, simulate
from thsa_verify.verification.evidence.metrics import paper_indexes

SC = Scenario(duration_s=14.0, command={"shape": "triangle", "amplitude": 15.0, "period_s": 24.0, "start_s": 0.5},
              load={"shape": "constant", "value": 29000.0})


def test_halving_the_step_moves_every_index_by_under_one_percent():
    # the fixed kernel's step (the adaptive solver's dt is only its log and switch-location grid)
    a = paper_indexes(simulate(resolve("full"), SC, dt=2e-5, solver="fixed"), 15.0)
    b = paper_indexes(simulate(resolve("full"), SC, dt=1e-5, solver="fixed"), 15.0)
    for k in ("I_mo_A", "I_ma_A", "E_vmax_pct", "t_bf_l_s", "t_fb_l_s"):
        assert a[k] is not None and b[k] is not None
        assert abs(a[k] - b[k]) <= 0.01 * abs(b[k]), (k, a[k], b[k])


def test_a_quarter_of_the_adaptive_tolerance_moves_every_index_by_under_half_a_percent():
    # the default solver's convergence: its error weights at tol 4 (the default) and at tol 1
    ra, rb = simulate(resolve("full"), SC), simulate(resolve("full"), SC, tol=1.0)
    assert ra.solver["solver"] == "adaptive" and rb.solver["accepted steps"] > 1.2 * ra.solver["accepted steps"]
    a, b = paper_indexes(ra, 15.0), paper_indexes(rb, 15.0)
    for k in ("I_mo_A", "I_ma_A", "E_vmax_pct", "t_bf_l_s", "t_fb_l_s"):
        assert a[k] is not None and b[k] is not None
        assert abs(a[k] - b[k]) <= 0.005 * abs(b[k]), (k, a[k], b[k])


def test_same_inputs_give_bit_identical_results():
    a = simulate(resolve("full"), SC, dt=5e-5)
    b = simulate(resolve("full"), SC, dt=5e-5)
    for name in a.channels:
        assert np.array_equal(a.channels[name], b.channels[name]), name
    assert a.events == b.events


def test_a_fault_scheduled_at_the_end_leaves_the_run_bit_identical_before_it():
    a = simulate(resolve("full"), SC, dt=5e-5)
    faulted = Scenario(**{**SC.__dict__, "faults": (Fault("external_jam", SC.duration_s),)})
    b = simulate(resolve("full"), faulted, dt=5e-5)
    for name in a.channels:
        assert np.array_equal(a.channels[name][:-1], b.channels[name][:-1]), name


def test_a_diverging_run_raises_an_error_naming_the_state_and_time():
    # the explicit step is stable for omega*dt < 2: a 2e4 times stiffer mesh breaks it
    cfg = resolve("full", sets=["gearbox.k_g=1e7"])   # a mesh far too stiff for the fixed step
    sc = Scenario(duration_s=2.0, command={"shape": "trapezoid", "amplitude": 15.0, "accel": 30.0, "start_s": 0.2},
                  load={"shape": "constant", "value": 0.0})
    with pytest.raises(SimulationDiverged, match=r"(motor speed|nut position|motor current|screw) left its physical range at t = 0\.\d+ s"):
        simulate(cfg, sc, dt=5e-5, solver="fixed")   # the explicit kernel's limit: the implicit one holds


def test_the_step_must_divide_the_control_period():
    with pytest.raises(ValueError, match="must divide"):
        simulate(resolve("full"), SC, dt=3e-5)


def test_gear_backlash_option_makes_the_motor_cross_the_free_play_before_it_lifts_the_load():
    sc = Scenario(duration_s=3.0, command={"shape": "triangle", "amplitude": 15.0, "period_s": 24.0, "start_s": 0.5},
                  load={"shape": "constant", "value": 29000.0})
    tight = simulate(resolve("full"), sc, dt=5e-5)
    loose = simulate(resolve("full", withs=["gear_backlash:backlash_deg=3"]), sc, dt=5e-5)
    # the lower pawl unloads (blocked -> freewheeling) only once the mesh is closed again
    assert loose.first_event("lower_free") > tight.first_event("lower_free") + 0.05
    assert loose.summary["max_disc"] > tight.summary["max_disc"]   # the RVDT sees the free play
