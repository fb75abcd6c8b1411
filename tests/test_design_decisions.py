"""The two design decisions of issue 11 that the tolerance campaign rests on, checked against the model.

THSA-PER-003 (derived from PER-001): the disk-spring stack damping is specified, and the campaign draws it
from what the specification admits. THSA-SAF-004: the no-back breakaway is screened at acceptance, with the
screw-nut friction's tolerance in the torque budget. Each test pins a bound of the shipped campaign spec to
the item that decided it, and shows on the model that the bound is on the right side of the failure.
"""
from __future__ import annotations

import math

import numpy as np
import yaml

from thsa_verify.model.result import SimResult
from thsa_verify.verification.project import current
from thsa_verify.verification.campaign.spec import load_spec
from thsa_verify.verification.evidence.case_run import load_path_damping, run_case
from thsa_verify.verification.evidence.cases import load_case

NOMINAL_MU_S = 7.0e-3   # Table 2
NOMINAL_F_C = 7.0e-3    # Table 2


def _item(item_id: str) -> dict:
    return yaml.safe_load((current().requirements / f"{item_id}.yaml").read_text())


def _bound(spec, key):
    return next(d for d in spec.parameters if d.key == key)


def _log(t, x_m, f_n, cmd=None) -> SimResult:
    cmd = np.zeros_like(t) if cmd is None else cmd
    ch = {"t": t, "noback_axial_mm": x_m * 1e3, "primary_path_force_N": f_n, "speed_cmd_mm_s": cmd}
    return SimResult(t=t, channels=ch, events=[], summary={}, sim_time_s=float(t[-1]), wall_s=0.0, dt=1e-3,
                     config_name="x", config_fingerprint="x")


def test_the_loop_energy_gives_back_a_viscous_damper_and_ignores_the_spring():
    period, c, k = 0.0667, 5.0e4, 3.0e6
    t = np.arange(0.0, 1.5, 1e-4)
    x = 1e-4 * np.sin(2 * math.pi * (t - 0.2) / period + 0.3)
    v = np.gradient(x, t)
    load = {"shape": "sine", "amplitude": 500.0, "period_s": period, "start_s": 0.2}
    got = load_path_damping(_log(t, x, -(k * x + c * v)), load)
    assert abs(got - c) / c < 2e-3
    assert abs(load_path_damping(_log(t, x, -(k * x + 0.5 * c * v)), load) - 0.5 * c) / c < 2e-3


def test_no_damping_figure_for_a_run_that_trims_or_is_not_a_sine_test():
    t = np.arange(0.0, 1.5, 1e-3)
    x = 1e-4 * np.sin(2 * math.pi * t / 0.0667)
    load = {"shape": "sine", "amplitude": 500.0, "period_s": 0.0667}
    assert load_path_damping(_log(t, x, -3e6 * x, cmd=np.full_like(t, 15.0)), load) is None
    assert load_path_damping(_log(t, x, -3e6 * x), {"shape": "constant", "value": 500.0}) is None


def test_the_campaign_draws_the_stack_damping_the_per_003_specification_admits():
    crit = _item("THSA-PER-003")["criteria"][0]
    per_stack = crit["threshold"] / 2.0          # two stacks in parallel inside the preload zone
    d = _bound(load_spec("tolerances"), "load_path.d_ds")
    assert math.isclose(d.low, 0.95 * per_stack)  # the minimum less 5 % for the hysteresis-loop measurement


def test_at_the_admitted_minimum_per_001_holds_on_5_1_and_below_the_old_range_it_fails():
    spec = load_spec("tolerances")
    low = _bound(spec, "load_path.d_ds").low
    case = load_case("paper-5.1-triangular-load")
    limit = next(c["threshold"] for c in _item("THSA-PER-001")["criteria"] if c.get("metric") == "E_vmax_pct")
    at_low = run_case(case, sets=[f"load_path.d_ds={low}"], dt=spec.dt_s).metrics["E_vmax_pct"]
    old_low = run_case(case, sets=["load_path.d_ds=20000.0"], dt=spec.dt_s).metrics["E_vmax_pct"]
    assert at_low < limit < old_low
    test_case = run_case(load_case("load-path-damping-test"), sets=[f"load_path.d_ds={low}"])
    assert test_case.metrics["load_path_damping_Ns_m"] < _item("THSA-PER-003")["criteria"][0]["threshold"]


def test_the_screened_breakaway_with_f_c_and_the_limiter_at_their_tolerances_raises_no_false_alarm():
    # Third round of THSA-SAF-004: the limiter's own setting tolerance (192 N*m +/-3 %) is in the budget. The worst
    # corner the campaign can draw (breakaway at the screen plus 3 measurement sigma, f_c +20 %, limiter at -3 %)
    # must neither slip nor alarm; a limiter 8 N*m under that low end (178 N*m: the corner's breakaway is 182.7 N*m,
    # the alarm fires from about 179.5 N*m) cannot break the no-back loose and fires the jam monitor.
    spec = load_spec("tolerances")
    mu, fc, tl = _bound(spec, "noback.mu_s"), _bound(spec, "screw.f_c"), _bound(spec, "gearbox.T_tl")
    assert math.isclose(mu.screen_limit, NOMINAL_MU_S * 1.05) and math.isclose(mu.screen_sigma, NOMINAL_MU_S * 0.005)
    assert math.isclose(mu.high, mu.screen_limit + 3 * mu.screen_sigma) and math.isclose(fc.high, NOMINAL_F_C * 1.2)
    assert math.isclose(tl.low, tl.nominal * 0.97) and math.isclose(tl.high, tl.nominal * 1.03)
    case = load_case("paper-5.2-triangular-speed")
    worst = [f"noback.mu_s={mu.high}", f"screw.f_c={fc.high}"]
    corner = run_case(case, sets=worst + [f"gearbox.T_tl={tl.low}"], dt=spec.dt_s).metrics
    under = run_case(case, sets=worst + [f"gearbox.T_tl={tl.low - 8.0}"], dt=spec.dt_s).metrics
    assert corner["false_alarms"] == 0 and corner["torque_limiter_slip_deg"] < 0.01
    assert under["false_alarms"] == 1 and under["torque_limiter_slip_deg"] > 1.0


SOFT_LOAD_PATH = ["load_path.k_p_u=4.505e7", "load_path.k_p_l=5.695e7", "load_path.b_pb=0.85"]  # campaign's soft corner


def test_at_the_limiters_high_end_a_slow_jam_on_the_soft_load_path_is_the_jam_monitors_not_the_load_paths():
    # The jam side of the same budget (THSA-SAF-011): the thrust the limiter lets through deflects the primary
    # path towards the tie bar. With the decided tie-bar clearance and LVDT threshold the jam monitor decides
    # even at the limiter's +3 % on the softest load path the campaign draws; with Table 2's 2.5 mm and the old
    # 2.3 mm threshold, even the old 185 N*m setting let the load-path monitor declare that jam.
    spec = load_spec("tolerances")
    tl = _bound(spec, "gearbox.T_tl")
    case = load_case("jam-down-tension-slow")
    item = _item("THSA-SAF-011")
    travel = next(c["threshold"] for c in item["criteria"] if c["metric"] == "detection_travel_mm")
    now = run_case(case, sets=SOFT_LOAD_PATH + [f"gearbox.T_tl={tl.high}"], dt=spec.dt_s)
    assert now.metrics["monitor"] == "jam" and now.metrics["detection_travel_mm"] <= travel
    lvdt = now.result.summary["max_lvdt"] * 1e3
    from thsa_verify.model.params import load_config
    full = load_config("full")
    assert lvdt < full.params["monitor.lvdt_threshold"].value < full.params["load_path.b_tb"].value
    old = run_case(case, sets=SOFT_LOAD_PATH + ["gearbox.T_tl=185", "load_path.b_tb=2.5", "monitor.lvdt_threshold=2.3"],
                   dt=spec.dt_s)
    assert old.metrics["monitor"] == "load_path"
