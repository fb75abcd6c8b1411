"""The no-back mechanism of paper section 3.3.1: ratchet states per quadrant follow from the
dynamics (friction disks, pawls, preload), not from a table."""
import numpy as np
import pytest

from thsa_verify.model.components.load_path import load_path_forces
from thsa_verify.model.params import resolve
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import simulate

F_P, K_DS, K_PU, K_PL, B_PB = 500.0, 1.5e6, 5.3e7, 6.7e7, 0.75e-3


def steady(direction: int, load_N: float, t_end=4.0, config="full", sets=()):
    """Trim at 15 mm/s in ``direction`` under a constant load; return (result, steady-phase mask)."""
    sc = Scenario(duration_s=t_end, command={"shape": "trapezoid", "amplitude": 15.0 * direction, "accel": 30.0,
                                             "start_s": 0.2}, load={"shape": "constant", "value": load_N})
    r = simulate(resolve(config, sets=list(sets)), sc, dt=5e-5)
    mask = (r.t > 1.0) & (r.t < t_end - 1.1)   # steady plateau (the ramp down starts at t_end - 1)
    return r, mask


def states(r, mask):
    return (bool(np.all(r["ratchet_upper_blocked"][mask] > 0.5)), bool(np.all(r["ratchet_lower_blocked"][mask] > 0.5)),
            bool(np.all(r["ratchet_upper_blocked"][mask] < 0.5)), bool(np.all(r["ratchet_lower_blocked"][mask] < 0.5)))


def test_lower_ratchet_blocks_when_trimming_down_under_tension():
    r, m = steady(-1, 20000.0)
    up_blk, lo_blk, up_free, lo_free = states(r, m)
    assert lo_blk and up_free  # aiding: the lower friction disk slips against its blocked wheel
    assert np.all(np.abs(r["noback_lower_torque_Nm"][m]) > 50.0)


def test_upper_ratchet_blocks_when_trimming_up_under_compression():
    r, m = steady(+1, -20000.0)
    up_blk, lo_blk, up_free, lo_free = states(r, m)
    assert up_blk and lo_free
    assert np.all(np.abs(r["noback_upper_torque_Nm"][m]) > 50.0)


@pytest.mark.parametrize("direction,load", [(+1, 20000.0), (-1, -20000.0)])
def test_both_ratchets_freewheel_under_opposing_load_above_twice_the_preload(direction, load):
    r, m = steady(direction, load)
    up_blk, lo_blk, up_free, lo_free = states(r, m)
    assert up_free and lo_free
    # the no-back then offers only the small freewheel torque
    assert np.all(np.abs(r["noback_upper_torque_Nm"][m]) < 1.0)
    assert np.all(np.abs(r["noback_lower_torque_Nm"][m]) < 1.0)


def test_opposing_light_load_keeps_the_unloaded_side_blocked_on_its_residual_preload():
    # trim down against 300 N of compression (< 2 F_p): the lower wheel is blocked and its disk
    # slips on the residual preload F_p - F/2 (section 3.3.1, Fig. 9 (c) before the preload vanishes)
    r, m = steady(-1, -300.0)
    assert np.all(r["ratchet_lower_blocked"][m] > 0.5)
    n_l = r["noback_lower_normal_N"][m]
    assert np.allclose(n_l, F_P - 150.0, rtol=0.05)


@pytest.mark.parametrize("load,holder", [(29000.0, "ratchet_lower_blocked"), (-29000.0, "ratchet_upper_blocked")])
def test_the_ratchet_facing_the_load_holds_the_surface_at_rest(load, holder):
    sc = Scenario(duration_s=1.0, command={"shape": "constant", "value": 0.0}, load={"shape": "constant", "value": load},
                  drive=False)
    r = simulate(resolve("full"), sc, dt=5e-5)
    assert np.all(r[holder] > 0.5)
    other = "ratchet_upper_blocked" if holder == "ratchet_lower_blocked" else "ratchet_lower_blocked"
    assert np.all(r[other] < 0.5)


def test_unloaded_side_preload_vanishes_above_twice_the_preload():
    def normals(force):
        lo, hi = -0.01, 0.01
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            f = load_path_forces(mid, 0.0, F_P, K_DS, 0.0, K_PU, K_PL, B_PB, 0.0)[0]
            lo, hi = (mid, hi) if f > force else (lo, mid)
        _, n_u, n_l, _, _ = load_path_forces(0.5 * (lo + hi), 0.0, F_P, K_DS, 0.0, K_PU, K_PL, B_PB, 0.0)
        return n_u, n_l
    for f in (0.0, 400.0, 800.0):          # Fig. 6: F_p -/+ F/2 below 2 F_p
        n_u, n_l = normals(f)
        assert n_u == pytest.approx(F_P - f / 2, rel=1e-3)
        assert n_l == pytest.approx(F_P + f / 2, rel=1e-3)
    for f in (1000.0, 5000.0, 29000.0):    # above 2 F_p: the unloaded side carries nothing
        n_u, n_l = normals(f)
        assert n_u == pytest.approx(0.0, abs=1.0)
        assert n_l == pytest.approx(f, rel=1e-3)
    n_u, n_l = normals(-5000.0)            # compression mirrors it
    assert n_l == pytest.approx(0.0, abs=1.0) and n_u == pytest.approx(5000.0, rel=1e-3)


def test_pawl_clearance_delays_the_lower_ratchet_switch_at_trim_reversal():
    sc = Scenario(duration_s=14.0, command={"shape": "triangle", "amplitude": 15.0, "period_s": 24.0, "start_s": 0.5},
                  load={"shape": "constant", "value": 29000.0})
    with_clearance = simulate(resolve("full"), sc, dt=5e-5).first_event("lower_blocked")
    without = simulate(resolve("full", withs=["noback_rotary_backlash:clearance_deg=0"]), sc, dt=5e-5).first_event("lower_blocked")
    # 6.1 deg of screw = 0.20 mm of nut travel at 2.5 mm/s^2 after the reversal: ~0.40 s (Table 4: 0.404 s)
    assert 0.3 < with_clearance - without < 0.5
    half = simulate(resolve("full", withs=["noback_rotary_backlash:clearance_deg=3.05"]), sc, dt=5e-5).first_event("lower_blocked")
    assert without < half < with_clearance
