"""Speed-loop design on the linearised drive (python-control)."""
import control
import pytest

from thsa_verify.model.control_design import design_speed_pi, plant
from thsa_verify.model.params import load_config, resolve
from thsa_verify.model.simulator import speed_loop


def test_pi_design_achieves_the_target_crossover_and_phase_margin():
    d = speed_loop(load_config("full"))
    assert d.omega_c == pytest.approx(115.0, rel=1e-3)
    assert d.phase_margin_deg == pytest.approx(60.0, abs=0.5)
    assert d.gain_margin_db > 6.0


def test_closed_loop_is_stable_and_margins_agree_with_a_direct_computation():
    cfg = load_config("full")
    d = speed_loop(cfg)
    P = plant(d.J_eq, d.b_eq, 0.38, cfg.si("control.omega_i"), cfg.si("control.dt_ctrl"))
    L = control.tf([d.Kp, d.Ki], [1, 0]) * P
    T = control.feedback(L, 1)
    assert all(p.real < 0 for p in control.poles(T))
    gm, pm, _, wc = control.margin(L)
    assert pm == pytest.approx(d.phase_margin_deg, abs=1e-6)


def test_an_unreachable_margin_is_an_error_not_a_silent_design():
    with pytest.raises(ValueError, match="not reachable"):
        design_speed_pi(3.8e-4, 6e-4, 0.38, 3000.0, 1e-4, 2000.0, 80.0)


def test_a_slower_loop_has_smaller_gains():
    fast = speed_loop(load_config("full"))
    slow = speed_loop(resolve("full", sets=["control.omega_c=30"]))
    assert slow.Kp < fast.Kp and slow.Ki < fast.Ki


def test_the_margins_are_judged_with_frozen_gains_on_the_compliant_plant():
    """Trust review finding 4: on the rigid design plant the phase margin is its own target (60 deg whatever the
    inertia); with the gains frozen on the compliant plant a plant that differs from the one designed for moves it."""
    from thsa_verify.model.params import resolve
    from thsa_verify.verification.evidence.analyses import speed_loop_margins

    shipped = speed_loop_margins(resolve("full"))
    assert shipped["design_phase_margin_deg"] == pytest.approx(60.0, abs=1e-6)
    assert 13.0 < shipped["axial_mode_hz"] < 16.0  # the THS mass on both disk-spring stacks
    assert abs(shipped["phase_margin_deg"] - 60.0) < 2.0 and shipped["gain_margin_db"] > 30.0
    heavy = speed_loop_margins(resolve("full", sets=["motor.J_m=1.8e-3"]))
    assert heavy["design_phase_margin_deg"] == pytest.approx(60.0, abs=1e-6)  # re-designed: reads its target back
    assert heavy["phase_margin_deg"] < 45.0  # the gains as loaded: fails PER-002
    slow = speed_loop_margins(resolve("full", sets=["control.dt_ctrl=5e-4"]))
    assert slow["gain_margin_db"] < shipped["gain_margin_db"] - 10.0
