"""A compiled variable-step, multirate integrator for the drive train of model/drivetrain.py (issue 14).

Same equations, same component functions, same EMCU: this module holds no physics of its own. What is
new is how a mechanics step is taken, how long it is, and how the EMCU is coupled to it.

Mechanics step (``integrate(..., mechanics=)``): ``implicit`` (the default) is model/linear_implicit.py,
the linearly implicit step of the same equations with every spring and damper implicit in the step's
discrete mode (steps up to 10 ms); ``explicit`` is the kernel's own plant step with ``p.run.dt = h``
(every force from the step's start, each body's own damping implicit: its springs bound it to H_MAX =
0.2 ms). The explicit one is kept to show what the implicit one buys (tools/bench_sim.py).

Multirate coupling (issue 14's "the EMCU and monitors still run at dt_ctrl": they *tick* at every dt_ctrl
sample with the values their sensors would read then; the mechanics' steps need not land on samples):

- Over a step the EMCU (fault schedule, monitors, brakes, speed and current loops, section 3.4 and
  section 2) ticks at every sample ``t_k = k * ctrl_every * dt`` (the kernel's time, bit for bit) in one
  pass, from the sensor values a quadratic extrapolation of the last accepted step's motion gives
  (``emcu_pass``: cubic Hermite on the angles and positions, linear on the speeds).
- The motor current (L_s di/dt = u - R_s i - k_e w_m, model/components/motor.py) is integrated exactly per
  sample for the inverter's piecewise-constant voltage ``u`` and the linear back-EMF; the mechanics receive
  the mean electromagnetic torque ``k_t * mean(i)`` of the span they step over and the load ``F_L`` at its
  end (the last sample's, held there). The end value is the linearly implicit step's consistent forcing:
  the stiff chain's quasi-static response to a load ramp is then exact, where the span's mean put a
  step-size-dependent offset between the full step and the half steps (it set 5.1's steps at 1.2 ms under
  its load ramp; with the end value 5.1 took 7 277 steps instead of 12 569 and agreed with dt/8 to
  0.001 % instead of 0.060 %, at the then tol 1); the extrapolated pair's load is the midpoint rule's.
- The coupling's error is checked: the motor speed the EMCU read at the step's end (extrapolated) against
  the one the mechanics reached, weighed as the motor speed's error coordinate (the speed loop reads it;
  the monitors' thresholds are far coarser).
- An EMCU decision that changes the mechanics (a POB engaging, a fault's onset) at a sample inside a step
  cuts the step there and retries it; the change then applies from that sample on, as in the kernel. A
  detection (drive frozen, inverter off) changes only the current and is taken in the pass.
- All EMCU state (controller, fault effects, monitor figures, events) is advanced tentatively and rolled
  back with a rejected step, so the accepted run sees every sample exactly once.

Error control by step doubling with local (Richardson) extrapolation: from the same state one step of ``h``
and two of ``h/2`` (the EMCU pass split at the midpoint gives each its own torque and load);
``2 * y(h/2, h/2) - y(h)`` is kept (second order; for the stiff decaying modes 2 R(z/2)^2 - R(z) of the
linearly implicit Euler step's R(z) = 1/(1 - z) is L-stable). The error is weighed per coordinate against
``ERROR_COORDINATES`` times ``tol``.

Events: each mechanics step reports the discrete mode it started in (``MODES``: stick/slip of every
friction contact and of the torque limiter, contacts open or closed, pawls engaged or ratcheting, the gear
efficiency's power-flow direction, the jam stop), and the end state's contact modes are read too
(model/linear_implicit.py state_mode), so a switch inside the second half step is seen. A step whose
sub-steps or end differ in mode contains a switching point: it is rejected and cut until ``h_min``, where
the two half steps are kept as they are (no extrapolation across a switch). Modes that toggle faster than
they can be located (``T_CHATTER``) are error-controlled only. With the implicit mechanics two kinds of
switch are not located, as no force jumps there: a pawl's ratcheting (its tooth reference following the
wheel, bits 14-15), and a freewheel's stick-slip (bits 2-3: its static and kinetic torques are the same
T_rw of Table 2; at that limit the decision flips on round-off, and the frozen jam's lower wheel had 18 000
such switches located after a 1e-12 change of its load).

Sliding mode of the efficiency's switch: the gear efficiency's power-flow switch (motor_side_torque:
T/(i eta) while the motor drives, T eta/i while the gear drives it) has no consistent branch at w_m = 0
when the first would reverse the shaft and the second drive it on (the POBs holding the motor, or the
speed loop holding it still under load). The fixed kernel chatters there (w_m flips sign step by step:
0.31 rpm at dt, 0.04-0.08 rpm at dt/8 on paper-5.3-jam, the mean motion zero); both mechanics steps take
its Filippov limit, w_m = 0 with the motor-side torque between the two branches (the explicit one only
under the POBs).

Exact stick: a stuck contact under a constant load below breakaway is a fixed point of both mechanics
steps for any ``h`` (zero velocities, balanced forces, the bristle unchanged), hence of the extrapolated
step too: no creep.

Logging: the row of every ``log_dt`` (a multiple of ``dt_ctrl``) is what the fixed kernel logs from the state
at that time (its force evaluation with the kernel's ``dt``, on a scratch copy; ``_log_row``). A row inside a
step is written once the step is accepted, from the state interpolated at its sample (positions by cubic
Hermite through their speeds, the speeds as that cubic's derivative, the rest linear) and the EMCU records and
current as the pass had them right after that sample's tick; its ratchet events then follow the step's EMCU
events in the record and ``integrate`` puts all events in time order (stable: at one sample the tick's first,
as in the kernel). Run-wide figures (peaks, limiter slip, post-freeze drift) are taken at every accepted half
step, the current's peaks at every sample.

``integrate`` fills the same log, events and summary records as ``run_kernel`` and returns the status
and the solver's counts (``STATS``). It is the default solver (model.params.DEFAULT_SOLVER); the fixed
kernel, the reference, is chosen with ``simulate(..., solver="fixed")``, ``verify simulate --solver fixed``
or ``solver: {method: {value: fixed, source: ...}}`` in a configuration; ``solver.tol`` (unit "-", default
``DEFAULT_TOL``) scales the error weights.
tools/bench_sim.py --solvers measures it against the fixed kernel and the kernel at dt/8.

Measured (session 18, 2 cores, load ~0.5; ``integrate`` against ``run_kernel`` on the same inputs, CPU time
of the thread, best of 4, two runs; default tol 4; the machine's speed varies between runs, the ratios less):

    case                          fixed     adaptive  speed-up   steps   vs dt/8 (dt/32 on the load-path failure)
    paper-5.2-triangular-speed    57.4 ms    7.5 ms   7.49-7.73x  3 744   indexes 0.135 %, events identical
    paper-5.1-triangular-load     34.8 ms    5.3 ms   6.44-6.67x  3 279   0.017 %
    paper-5.3-jam                 15.3 ms    2.5 ms   5.99-6.03x  1 857   0.185 %
    paper-5.3-load-path-failure   21.2 ms    3.3 ms   6.30-6.49x  2 368   0.491 % (the fixed kernel: 8.6 %)

tools/bench_sim.py --solvers (simulate()'s CPU time, with its Python overhead of ~0.6-1.2 ms in both), over
six runs at load 0.2-0.9: 6.1-6.8x (5.2), 5.4-5.7x (5.1), 4.9-5.4x (jam; 5.19-5.41x since the set-up of
simulate() was trimmed), 5.3-5.5x (load-path failure); 1300-2800x real time. On every one of the 22
simulation cases of the suite it runs with the same events as the kernel at dt/8, the worst paper index
0.21 % off it. What moved it from 2.5-4.7x (session 17): numba's reference counting off in the loop
and the implicit step (its locked increments were 16-55 % of the jam's samples under perf), the EMCU pass's
per-sample arithmetic hoisted, the profiles' numpy temporaries (11 ms of simulate() on 5.2, both solvers),
the default tol 4, and five stretches where a first-order term or a weight set the steps for no force: the
torque limiter's slip (backward Euler on the mesh deflection's relaxation), the slip angle's weight, the
gimbal position inside a failed attachment's play (an approach), the screw-nut friction's level (following
the ball loads in the step), and the released brakes' stick flag (not a mode).

Where the time goes now: the EMCU pass, ~25 ns a sample (5.2: ~6 ms of its 7.5), and the mechanics, ~0.8-1.3
us an accepted step (three implicit steps, the error estimate, the log rows inside).

The whole suite's margins (``verify run --no-explore`` with this solver made the default, against the kernel
at dt/8): all 13 requirements pass and every margin is within 0.00023 of the dt/8 one (the kernel at dt:
within 0.0033). The last one to agree was THSA-PER-003's sinusoidal damping test (c_eq, the primary path's
energy per cycle over pi omega X^2 from the 1 ms rows, F_lp = k x + c v on each row's state): with the rows'
speeds interpolated linearly inside a step they lagged the positions' derivative and c_eq read 0.19 % low
(79 727 against 79 880 N*s/m, margin 0.3288 against 0.3313); the rows now take the speeds as the derivative
of the positions' cubic (_interpolate): 79 889, margin 0.3315. Not the cause, tried before that was found:
locating the freewheels' stick-slip, the held motor's power-flow switch (all 540 of that case's switch
rejections; eta = 1 left the gap), the bristles' stiffness. The test is not quite in steady state after its
three settling cycles (the nut's mean drifts ~7e-5 mm a cycle, which the metric's peak-to-peak amplitude
includes): at tol 0.25 its c_eq is 0.05 % low, so the metric might settle longer.

Cost floor of any compiled variable-step solver here (issue 14, step 1; ``tools/bench_sim.py --floor``,
session 5, load ~6 on 2 cores, CPU s on one thread). The EMCU must tick at every dt_ctrl sample whatever
the method, so the budget is counted per sample: the fixed kernel takes 310-335 ns a sample (5.2: 76 ms
for 245 000 samples), so ">= 5x" leaves 62-67 ns a sample and ">= 1000x real time" 100 ns. The EMCU alone
(``emcu_pass``: tick, dense output, exact current; one pass a step) costs 62-74 ns a sample for steps of
one sample, 24-32 ns for steps of 10 samples; with the kernel's exact mechanics and the EMCU reading a
one-pass quadratic extrapolation over macro steps, the worst paper index moves 0.04 / 0.15 / 0.34 % on 5.2
for 1 / 5 / 10 ms steps and <= 0.008 % on 5.1, the jam and the load-path failure. LSODA on the continuous
reference takes 1697 steps and 472 Jacobians on 5.2 (2630 and 690 on 5.1).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from thsa_verify.model import layout as L
from thsa_verify.model.drivetrain import (
    axial_paths, disk_friction, diverged, emcu_tick, freewheel_friction, gear_train, jam_stop, load_path_damping,
    motor_electrical, motor_shaft, nut_and_ths, power_off_brakes, ratchet_observation, ratchet_wheel, run_wide_figures,
    screw_axial, screw_nut, screw_rotation, store_step, upper_gimbal, write_row,
)
from thsa_verify.model.components.noback import pawl_lower, pawl_upper
from thsa_verify.model.linear_implicit import STATE_MODE_BITS, T_FLOW_EPS, implicit_step, state_mode, work_array

# Error coordinates: the states, except that where a force reads the difference of two large
# coordinates the error is weighed on that difference (as model/ivp_reference.py integrates them):
# mesh deflection instead of the motor angle, ball contact deflections instead of the ball and nut
# positions, pawl approach instead of the wheel angle, primary-path deflection instead of the screw's
# axial position. Each weight is about what its force resolves (an error of one weight moves it by
# ~1 N or 0.01-0.1 N*m); ``tol`` scales them all. The pawl references themselves are not weighed, and the
# approach not beyond -clearance: while a wheel ratchets its reference trails it by one step (h * omega),
# with the pawl out of contact. The screw angle, the screw speed and the nut speed (session 17: 1e-5 rad,
# 5e-5 rad/s, 5e-6 m/s; were 1e-6, 1e-5, 1e-6, finer than any force or index reads them, and set the
# implicit mechanics' steps on 5.2's speed ramps and 5.1's load ramp): the absolute screw angle reaches a
# force only through the secondary nut's e_rn (1e-5 rad * l_s/2pi * k_sec = 1.9 N when closed; the ball
# contacts and the mesh have their own coordinates), the screw speed through the mesh and bristle dampers
# and the Stribeck and helix slopes (2.5e-3 to 0.04 N*m), the nut speed through the contact dampers (1-3 N)
# and the trim speed (0.005 mm/s; 5.2's E_vmax peak needs 0.006 mm/s for 0.5 %). tools/bench_sim.py
# --solvers shows the indexes within 0.2 % of dt/8 on 5.2, 5.1 and the jam with them (0.135 / 0.017 / 0.185 %).
# The torque limiter's slip angle phi (session 18: 1e-5 rad, was 1e-7) reaches no force either: the mesh reads
# the deflection th_m/i - th_s - phi, weighed on its own; only the slip channel and slip_total read phi itself
# (1e-5 rad = 0.0006 deg of the jam's 6.1 deg). At 1e-7 it set the jam's steps through the whole slip.
ERROR_COORDINATES: dict[str, float] = {
    "mesh deflection th_m/i - th_s - phi": 1e-7, "w_m": 1e-2, "phi": 1e-5, "th_s": 1e-5, "w_s": 5e-5,
    "upper pawl approach th_u - ref_u": 1e-7, "w_u": 1e-4, "lower pawl approach ref_l - th_l": 1e-7, "w_l": 1e-4,
    "ref_u": math.inf, "ref_l": math.inf, "primary path deflection x_s - x_g": 2e-8, "v_s": 1e-5,
    "x_g": 2e-9, "v_g": 1e-5, "ball-nut deflection a_x x_n - d_b": 5e-9, "v_n": 5e-6,
    "ball-screw deflection d_b - a_th th_s - a_x x_s": 5e-9, "v_b": 1e-3, "cur": 1e-3, "F_du": 0.05,
    "F_dl": 0.05, "F_ru": 0.01, "F_rl": 0.01, "F_br": 0.01,
}
ATOL_VECTOR = np.array(list(ERROR_COORDINATES.values()))
assert len(ATOL_VECTOR) == len(L.STATE)


# A pawl's approach is a force only once it touches (k_p * 1e-7 rad = 0.06 N*m); short of the tooth its error
# only shifts the engagement, by error / wheel speed: weighed 100x coarser there (1e-5 rad, 10 us at 1 rad/s,
# where the issue asks the switching clocks to 1 ms), continuously through contact.
APPROACH_OPEN_SCALE = 0.01


@njit(cache=True, inline="always")
def _approach(a):
    return a if a >= 0.0 else APPROACH_OPEN_SCALE * a


# The upper gimbal's position is weighed as the attachment's deflection (2e-9 m * k_att ~ 1 N). Once a
# load-path failure has put a backlash there (fx.att_gap), the attachment is a contact: inside its play the
# position reaches no force (the primary path reads x_s - x_g, weighed on its own) and its error only shifts
# the contact, so it is weighed as an approach, 100x coarser while open (as the pawls'). Held at 2e-9 m
# through the play, the free gimbal set 15-60 us steps for 30 ms after the failure (1 200 of the
# load-path-failure case's 2 900 steps).
_X_G = list(L.STATE).index("x_g")


@njit(cache=True, inline="always")
def error_coordinates(p, fx, Yf, slot, s, out):
    """``out`` = the error coordinates (ERROR_COORDINATES order) of state row ``slot`` (record ``s``;
    ``fx`` the fault effects in force)."""
    for j in range(out.shape[0]):
        out[j] = Yf[slot, j]
    d = p.derived
    out[0] = s.th_m / p.gearbox.i - s.th_s - s.phi
    c = p.noback.clearance                 # beyond -c the wheel ratchets: the approach stops there
    out[5] = _approach(max(s.th_u - s.ref_u, -c))
    out[7] = _approach(max(s.ref_l - s.th_l, -c))
    out[11] = s.x_s - s.x_g
    out[15] = d.a_x * s.x_n - s.d_b
    out[17] = s.d_b - d.a_th * s.th_s - d.a_x * s.x_s
    if fx.att_gap > 0.0:
        out[_X_G] = _approach(abs(s.x_g) - fx.att_gap)


# Discrete modes a plant step reports (bit -> what it is); a change inside a step is a switching event.
# Bit 4 is the POBs' stick-slip while a brake is applied, the same as bit 18 (session 18): a released brake's
# zero-limit bristle flips stuck and slipping with the motor speed's sign and exerts no force, so it is no mode.
MODES: tuple[str, ...] = (
    "upper no-back disk stuck", "lower no-back disk stuck", "upper freewheel stuck", "lower freewheel stuck",
    "POB stuck (= POBs holding)", "torque limiter stuck", "tie bar closed", "secondary nut closed",
    "gimbal attachment closed",
    "no-back contact closed", "upper disk spring loaded", "lower disk spring loaded", "upper pawl engaged",
    "lower pawl engaged", "upper pawl ratcheting", "lower pawl ratcheting", "motor drives the gear",
    "jam stop in contact", "POBs holding",
)
N_MODES = len(MODES)

# Solver counts written into ``stats`` (index -> meaning).
STATS: tuple[str, ...] = ("accepted steps", "rejected for error", "rejected at a switch", "plant evaluations",
                          "switches located at h_min", "smallest step (s)", "largest step (s)",
                          "chattering modes let through", "step wanted when the control stalled (s)",
                          "EMCU samples ticked", "steps cut at an EMCU decision",
                          "steps set by the EMCU's predicted motor speed")
STALLED = 5          # summary.fail_code: the step control stalled (model.simulator.FAIL_STATES)
# A mode located twice within this time is chattering (e.g. the gear efficiency's power-flow direction
# while the motor stands still, its speed at round-off level): its toggles are not located until it has
# been quiet this long. Its steps are still error-controlled.
T_CHATTER = 1e-3    # s (the log period)
MAX_REJECTS = 12    # a mode that rejects more steps than this within T_CHATTER is chattering too
N_STATS = len(STATS)
# Slots of the state work arrays: the accepted state, the full step, the half steps, a scratch copy, the
# step's start (the log rows inside a step are interpolated between it and the accepted state).
Y, BIG, HALF, SCRATCH, START = 0, 1, 2, 3, 4
N_SLOTS = 5
# Slots of the EMCU records (controller, fault effects, summary): the live one, its snapshot at the
# step's start (restored when a step is rejected), and (summary only) the full step's scratch figures.
LIVE, SNAP, FIG_BIG = 0, 1, 2
# Default scale of the error weights (session 18: 4, was 1). Measured on all 22 simulation cases of the suite
# (scratch comparison against the fixed kernel at dt/8): at 4 every event is the reference's, the worst paper
# index is 0.21 % off dt/8 (0.11-0.19 % at 1; the load-path failure 0.491 % off dt/32 at 1, 2, 4, 8 and 16
# alike: that offset is not the step's), the fault figures within 1 %; the track cases' indexes move from
# 0.002-0.04 % to 0.03-0.12 %. The weights are each about what its force resolves (ERROR_COORDINATES), so 4
# is ~4 N or 0.04-0.4 N*m per step: the steps fall by 1.9-2.3x (5.2 7 040 -> 3 820; 3 744 after the later
# changes of session 18).
DEFAULT_TOL = 4.0
# Largest step of the explicit mechanics (the kernel's plant step): two EMCU samples. Its springs act
# explicitly (only each body's own damping is implicit), so the stiffest lightly damped mode bounds the
# step: the upper gimbal on its attachment (k_att / m_ug: 4080 rad/s, zeta 0.4) and the bristles of the
# stuck contacts. Beyond it the error control lets such a mode ring at the tolerance's level: with 3e-4 s
# the held nut of hold-tension-limit-load moved by 17 nm after 2 s, with 2e-4 s by 1e-13 mm (measured
# when it was the only mechanics).
H_MAX = 2e-4      # s
# Mechanics steps (integrate's ``mechanics``) and the largest step each takes: the kernel's plant step
# (H_MAX) or model/linear_implicit.py (every spring and damper implicit: 10 ms, where the EMCU reading the
# one-pass extrapolation moves 5.2's worst index by 0.34 % in the cost floor's emulation below; the
# coupling check bounds it step by step).
MECHANICS: dict[str, float] = {"explicit": H_MAX, "implicit": 1e-2}


@njit(cache=True, inline="always")
def _bit(flag, k):
    return (1 << k) if flag else 0


# Not inlined at numba's IR level (four call sites would each copy the whole step): LLVM still may.
@njit(cache=True, error_model="numpy")
def plant_step(p, ctl, fx, s, m, fig, row, do_log, own_current, T_em_mean, F_L):
    """The kernel's plant step (model/drivetrain.py run_chunk, forces then bodies) of length p.run.dt.

    Advances the state record ``s`` (STATE_DTYPE) and the stick flags in ``m`` (MEMO_DTYPE); run-wide
    figures go to ``fig`` (SUMMARY_DTYPE). With ``own_current`` the current is advanced by the kernel's
    own step (``motor_electrical``) and drives the torque, as in the kernel (the logged rows); without,
    the current ``s.cur`` is left alone and the motor receives ``T_em_mean``, the step's mean
    electromagnetic torque from the EMCU pass. ``F_L`` is the load on the nut over the step. With
    ``do_log`` only the row is written, from the forces at the step's start (ratchet flags left to the
    caller), and the state, the stick flags and ``fig`` are left as they were (mode bits 0). Returns (mode
    bits, upper pawl torque, lower pawl torque).
    """
    h = p.run.dt
    clearance = p.noback.clearance
    w_m = s.w_m; w_s = s.w_s; w_u = s.w_u; w_l = s.w_l; v_s = s.v_s; v_g = s.v_g; v_n = s.v_n
    x_s = s.x_s; x_g = s.x_g; x_n = s.x_n
    # ---------------------------------------------------------------- forces (Fig. 2, motor to THS)
    if own_current:
        cur, T_em = motor_electrical(p, ctl, s.cur, w_m)
    else:
        cur = s.cur
        T_em = T_em_mean
    T_tl, phidot, T_mot = gear_train(p, s.th_m, w_m, s.th_s, w_s, s.phi, m.tl_stuck)
    tl_stuck = phidot == 0.0
    F_lp, N_u, N_l, lp_contact, F_tb, tb_closed, F_att, att_closed = axial_paths(p, fx, x_s, v_s, x_g, v_g)
    d_b, v_b, F_bs, F_nb, F_snt, c_snf, e_rn, F_rn, rn_closed = screw_nut(p, fx, s.th_s, w_s, x_s, v_s, x_n, v_n,
                                                                         s.d_b, s.v_b)
    F_du, st_du, T_du = disk_friction(p, s.F_du, m.st_du, w_s - w_u, N_u)
    F_dl, st_dl, T_dl = disk_friction(p, s.F_dl, m.st_dl, w_s - w_l, N_l)
    F_ru, st_ru, T_ru = freewheel_friction(p, s.F_ru, m.st_ru, w_u)
    F_rl, st_rl, T_rl = freewheel_friction(p, s.F_rl, m.st_rl, w_l)
    T_cu, ref_u = pawl_upper(s.th_u, w_u, s.ref_u, clearance, p.noback.k_p, p.noback.d_p)
    T_cl, ref_l = pawl_lower(s.th_l, w_l, s.ref_l, clearance, p.noback.k_p, p.noback.d_p)
    F_br, st_br, T_br, br_holding = power_off_brakes(p, ctl, s.F_br, m.st_br, w_m)
    F_stop, c_stop = jam_stop(p, fx, x_n, v_n)
    if do_log:
        # a log row reads the forces only: the state is left as it was (_log_row's record is a scratch copy)
        write_row(row, ctl, 0.0, v_n, cur, w_m, w_s, x_n, m.x_n0, x_s, e_rn, False, False, T_du, T_dl, T_em, s.phi,
                  F_lp, F_tb, F_rn, T_tl, x_g, N_u, N_l)
        return 0, T_cu, T_cl
    mode = (_bit(st_du, 0) | _bit(st_dl, 1) | _bit(st_ru, 2) | _bit(st_rl, 3) | _bit(br_holding, 4) | _bit(tl_stuck, 5)
            | _bit(tb_closed, 6) | _bit(rn_closed, 7) | _bit(att_closed, 8) | _bit(lp_contact, 9) | _bit(N_u > 0.0, 10)
            | _bit(N_l > 0.0, 11) | _bit(T_cu != 0.0, 12) | _bit(T_cl != 0.0, 13) | _bit(ref_u != s.ref_u, 14)
            | _bit(ref_l != s.ref_l, 15) | _bit(T_tl * w_m > 0.0 and abs(T_tl) > T_FLOW_EPS, 16)
            | _bit(c_stop != 0.0, 17) | _bit(br_holding, 18))
    run_wide_figures(fig, ctl, cur, T_em, T_tl, phidot, h, F_tb, F_rn, F_lp, st_br, w_m, x_n)
    if abs(F_bs * p.derived.a_th) > fig.peak_T_bs:
        fig.peak_T_bs = abs(F_bs * p.derived.a_th)
    # ---------------------------------------------------------------- velocity update, body by body
    c_lp = load_path_damping(p, lp_contact, N_u, N_l)
    w_m_new = motor_shaft(p, w_m, T_em, T_mot, T_br, tl_stuck, br_holding)
    if br_holding and T_tl != 0.0:
        # Sliding mode of the held motor (Filippov): the gear efficiency takes the power-flow direction
        # (model/components/gearbox.py motor_side_torque); if the motor-drives branch (T/(i eta)) would
        # reverse the shaft and the gear-drives branch (T eta/i) would drive it forwards, neither is
        # consistent: the shaft stays on w_m = 0, the motor-side torque some value between the two.
        # The fixed kernel chatters about that surface (w_m flips sign every step, its mean motion is
        # this one); here it is taken exactly, so the chatter does not set the steps.
        i_g = p.gearbox.i
        eta = p.gearbox.eta
        w_fwd = motor_shaft(p, w_m, T_em, T_tl / (i_g * eta), T_br, tl_stuck, br_holding)
        w_bwd = motor_shaft(p, w_m, T_em, T_tl * eta / i_g, T_br, tl_stuck, br_holding)
        if T_tl * w_fwd <= 0.0 and T_tl * w_bwd > 0.0:
            w_m_new = 0.0
    w_m = w_m_new
    w_s = screw_rotation(p, w_s, T_tl, F_bs, T_du, T_dl, F_snt, F_rn, tl_stuck, st_du, st_dl, c_snf, rn_closed)
    w_u = ratchet_wheel(p, w_u, T_du, T_ru, T_cu, st_du, st_ru)
    w_l = ratchet_wheel(p, w_l, T_dl, T_rl, T_cl, st_dl, st_rl)
    v_s = screw_axial(p, v_s, F_lp, F_bs, F_snt, F_tb, F_rn, c_lp, tb_closed, rn_closed, c_snf)
    v_g = upper_gimbal(p, v_g, F_lp, F_att, c_lp, att_closed)
    v_n = nut_and_ths(p, v_n, F_nb, F_snt, F_rn, F_L, F_stop, c_stop, rn_closed, c_snf)
    store_step(s, m, h, phidot, w_m, w_s, w_u, w_l, v_s, v_g, v_n, ref_u, ref_l, F_du, F_dl, F_ru, F_rl, F_br, st_du,
               st_dl, st_ru, st_rl, st_br, tl_stuck)
    s.d_b = d_b; s.v_b = v_b; s.cur = cur
    return mode, T_cu, T_cl


# ==================================================================== dense output and the EMCU pass
# Sensor coordinates of the dense output: positions (motor angle, screw angle, screw axial, nut) and
# their speeds, in STATE order of the pairs (th_m, w_m), (th_s, w_s), (x_s, v_s), (x_n, v_n).
N_DENSE = 4


@njit(cache=True, inline="always")
def _hermite(tau, H, p0, v0, p1, v1):
    """Cubic Hermite through (p0, v0) at 0 and (p1, v1) at H, at ``tau``."""
    u = tau / H
    a = 1.0 - u
    return (1.0 + 2.0 * u) * a * a * p0 + u * a * a * H * v0 + u * u * (3.0 - 2.0 * u) * p1 - u * u * a * H * v1


@njit(cache=True, inline="always")
def _dense_from(s, P, V):
    P[0] = s.th_m; P[1] = s.th_s; P[2] = s.x_s; P[3] = s.x_n
    V[0] = s.w_m; V[1] = s.w_s; V[2] = s.v_s; V[3] = s.v_n


@njit(cache=True, inline="always")
def _n_active(active):
    n = 0
    for j in range(active.shape[0]):
        if active[j]:
            n += 1
    return n


@njit(cache=True, error_model="numpy")
def emcu_pass(p, ctl, fx, active, summ, events, cmd, load, faults, dt_log, k_next, ta, tb, t_i, H_i, P0, V0, P1, V1,
              cur, row_every, ctl_bytes, fx_bytes, snap_ctl, snap_fx, snap_cur, snap_k, n_snap):
    """The EMCU and the motor current from ``ta`` to ``tb``, the mechanics given by a dense output.

    The dense output runs from (P0, V0) at ``t_i`` to (P1, V1) at ``t_i + H_i`` (``_hermite`` on the
    positions, linear on the speeds). Every sample ``t_k`` with ``k >= k_next`` and ``t_k < tb`` ticks
    as in the kernel (fault schedule, monitors, brakes, loops: model/drivetrain.py) from the sensor
    values at ``t_k``. Between ticks the current follows L_s di/dt = u - R_s i - k_e w_m exactly for the
    held voltage ``u`` and the linear speed (inverter off: no current, as ``motor_electrical``).

    ``dt_log`` is the kernel's step (``p.run.dt`` holds the mechanics' step here), which times the samples.
    Returns (cut, integral of the current over the pass (A*s), integral of the load F_L (N*s), current at
    the end, next sample). ``cut`` is -1, or the time of the sample at which a POB engaged or a fault
    began (the pass stops there, right after that tick: the mechanics must change at it).

    Log rows inside the step (every ``row_every``-th sample; 0: none): right after such a sample's tick
    the controller and fault-effect records (their byte views ``ctl_bytes``, ``fx_bytes``) and the current
    are copied into slot ``n_snap[0]`` of ``snap_ctl``, ``snap_fx``, ``snap_cur`` (``snap_k`` the sample),
    so the row can be written once the step is accepted, from the state interpolated at that sample.
    """
    ctrl_every = int(p.derived.ctrl_every)
    R = p.motor.R_s
    L_s = p.motor.L_s
    k_e = p.motor.k_e
    lam = R / L_s
    dt_c = p.control.dt_ctrl
    e_c = math.exp(-lam * dt_c)
    q_c = (1.0 - e_c) / lam
    inv_R = 1.0 / R
    inv_H = 1.0 / H_i
    # the dense output's motor speed is linear: its slope, hence the particular solution's B, is the pass's
    B = -k_e * ((V1[0] - V0[0]) * inv_H) * inv_R
    b1 = ctl.b1
    b2 = ctl.b2
    n_act = _n_active(active)
    t = ta
    w_a = V0[0] + (V1[0] - V0[0]) * ((ta - t_i) * inv_H)
    imp_cur = 0.0
    imp_load = 0.0
    k = k_next
    # the next log row's sample (no integer division in the loop); none without rows
    k_row = ((k + row_every - 1) // row_every) * row_every if row_every > 0 else -1
    while True:
        t_k = (k * ctrl_every) * dt_log
        t_b = t_k if t_k < tb else tb
        u_b = (t_b - t_i) * inv_H
        w_b = V0[0] + (V1[0] - V0[0]) * u_b
        dlt = t_b - t
        if dlt > 0.0:
            if p.run.drive_on > 0.5 and not ctl.frozen:
                # exact solution for u held, w_m linear: particular A + B*tau plus the decaying homogeneous part
                A = (ctl.u - k_e * w_a - L_s * B) * inv_R
                if abs(dlt - dt_c) < 1e-15:
                    e = e_c
                    q = q_c
                else:
                    e = math.exp(-lam * dlt)
                    q = (1.0 - e) / lam
                i0 = cur - A
                imp_cur += A * dlt + 0.5 * B * dlt * dlt + i0 * q
                cur = A + B * dlt + i0 * e
                if abs(cur) > summ.peak_cur:
                    summ.peak_cur = abs(cur)
                    summ.peak_T_em = p.motor.k_t * abs(cur)
            else:
                cur = 0.0
            imp_load += ctl.F_L * dlt
            t = t_b
        w_a = w_b
        if t_k >= tb:
            break
        # ------------------------------------------------------------ EMCU tick at t_k from the dense output
        # cubic Hermite (_hermite) on the positions at u_b, its four basis functions shared
        a_b = 1.0 - u_b
        h00 = (1.0 + 2.0 * u_b) * a_b * a_b
        h10 = u_b * a_b * a_b * H_i
        h01 = u_b * u_b * (3.0 - 2.0 * u_b)
        h11 = -u_b * u_b * a_b * H_i
        th_m = h00 * P0[0] + h10 * V0[0] + h01 * P1[0] + h11 * V1[0]
        th_s = h00 * P0[1] + h10 * V0[1] + h01 * P1[1] + h11 * V1[1]
        x_s = h00 * P0[2] + h10 * V0[2] + h01 * P1[2] + h11 * V1[2]
        x_n = h00 * P0[3] + h10 * V0[3] + h01 * P1[3] + h11 * V1[3]
        w_s = V0[1] + (V1[1] - V0[1]) * u_b
        emcu_tick(p, ctl, fx, active, faults, cmd, load, k, t_k, th_m, w_b, th_s, w_s, x_s, x_n, cur, events, summ)
        if k == k_row:
            # a log row's sample inside the step: the EMCU records as the row reads them, right after the tick
            k_row += row_every
            j = n_snap[0]
            if j < snap_cur.shape[0]:
                for i in range(ctl_bytes.shape[0]):
                    snap_ctl[j, i] = ctl_bytes[i]
                for i in range(fx_bytes.shape[0]):
                    snap_fx[j, i] = fx_bytes[i]
                snap_cur[j] = cur
                snap_k[j] = k
                n_snap[0] = j + 1
        k += 1
        if ctl.b1 != b1 or ctl.b2 != b2 or (n_act < active.shape[0] and _n_active(active) != n_act):
            return t_k, imp_cur, imp_load, cur, k
    return -1.0, imp_cur, imp_load, cur, k


@njit(cache=True, inline="always")
def _mechanics(p, ctl, fx, s, m, fig, row, T_em_mean, F_L, implicit, W):
    """One mechanics step of p.run.dt: the kernel's plant step, or with ``implicit`` the linearly implicit
    one of model/linear_implicit.py; returns the mode bits."""
    if implicit:
        mode, _a, _b = implicit_step(p, ctl, fx, s, m, fig, T_em_mean, F_L, W)
    else:
        mode, _a, _b = plant_step(p, ctl, fx, s, m, fig, row, False, False, T_em_mean, F_L)
    return mode


# Position-speed pairs of the state (STATE order): cubic Hermite between a step's ends; the rest linear.
_INDEX = {name: k for k, name in enumerate(L.STATE)}
_PAIRS = tuple((_INDEX[q], _INDEX[v]) for q, v in (
    ("th_m", "w_m"), ("th_s", "w_s"), ("th_u", "w_u"), ("th_l", "w_l"), ("x_s", "v_s"), ("x_g", "v_g"), ("x_n", "v_n"),
    ("d_b", "v_b")))
_POSITION = np.zeros(len(L.STATE), dtype=np.int64) - 1       # index of each position's speed, -1 if not a position
_SPEED = np.zeros(len(L.STATE), dtype=np.int64) - 1          # index of each speed's position, -1 if not a speed
for _q, _v in _PAIRS:
    _POSITION[_q] = _v
    _SPEED[_v] = _q


@njit(cache=True, inline="always")
def _interpolate(Yf, a, b, out, tau, H):
    """State row ``out`` = the step from row ``a`` to row ``b`` (length ``H``) at ``tau``: positions by cubic
    Hermite through their speeds and the speeds as that cubic's derivative (consistent with the positions:
    a linear speed lowered an oscillation's logged damper force by ~(omega h)^2 / 12 against the positions'
    derivative, 0.2 % of the damping test's c_eq), everything else linear."""
    u = tau / H
    for i in range(Yf.shape[1]):
        v = _POSITION[i]
        q = _SPEED[i]
        if v >= 0:
            Yf[out, i] = _hermite(tau, H, Yf[a, i], Yf[a, v], Yf[b, i], Yf[b, v])
        elif q >= 0:
            Yf[out, i] = ((6.0 * u * u - 6.0 * u) * (Yf[a, q] - Yf[b, q]) / H + (3.0 * u * u - 4.0 * u + 1.0) * Yf[a, i]
                          + (3.0 * u * u - 2.0 * u) * Yf[b, i])
        else:
            Yf[out, i] = Yf[a, i] + (Yf[b, i] - Yf[a, i]) * u


@njit(cache=True, inline="always")
def _copy_memo(M, a, b):
    M[b].st_du = M[a].st_du; M[b].st_dl = M[a].st_dl; M[b].st_ru = M[a].st_ru; M[b].st_rl = M[a].st_rl
    M[b].st_br = M[a].st_br; M[b].tl_stuck = M[a].tl_stuck; M[b].x_n0 = M[a].x_n0


@njit(cache=True)
def _log_row(p, ctl, fx, s, m, fig, row, t, dt_log, blk_u, blk_l, first, T_block, events, summary):
    """The kernel's log row at ``t`` from state ``s`` (the kernel's force evaluation with its own step, the
    current by its own step; ``s`` and ``m`` are left as they were) and the EMCU records ``ctl``, ``fx`` as
    they were at ``t``; the ratchet states judged as the kernel judges them, with their events. Returns
    (blk_u, blk_l, the divergence guards' code for the state at ``t``: 0 if none)."""
    code = diverged(s.w_m, s.x_n, m.x_n0, s.cur, s.w_s, s.x_s, s.w_l, s.w_u)
    dt_mech = p.run.dt
    p.run.dt = dt_log
    _mode, T_cu, T_cl = plant_step(p, ctl, fx, s, m, fig, row, True, True, 0.0, ctl.F_L)
    p.run.dt = dt_mech
    blk_u, blk_l = ratchet_observation(T_cu, T_cl, T_block, blk_u, blk_l, first, events, summary, t)
    row.t = t
    row.ratchet_upper_blocked = 1.0 if blk_u else 0.0
    row.ratchet_lower_blocked = 1.0 if blk_l else 0.0
    return blk_u, blk_l, code


@njit(cache=True, inline="always")
def _copy_slot(Yf, M, a, b):
    _copy_row(Yf, a, b)
    _copy_memo(M, a, b)


@njit(cache=True, inline="always")
def _emcu_copy(ctl_b, fx_b, sum_b, acts, a, b):
    """EMCU records (controller, fault effects, summary with its events count, fault flags): slot a -> b."""
    _copy_row(ctl_b, a, b)
    _copy_row(fx_b, a, b)
    _copy_row(sum_b, a, b)
    _copy_row(acts, a, b)


@njit(cache=True, inline="always")
def _copy_row(x, a, b):
    """Row a -> row b of a 2-D array, element by element (numba's slice assignment of a byte view's rows
    costs ~10x this loop, which LLVM turns into a block copy)."""
    for j in range(x.shape[1]):
        x[b, j] = x[a, j]


N_WORK = 11          # run_multirate's float work rows: ec_half, ec_big, P0, V0, P1, V1, acc and four per-mode rows


@njit(cache=True, error_model="numpy", _nrt=False)
def run_multirate(p, cmd, load, faults, n_steps, log, events, tol, h_min, h_max, atol, Ys, Yf, M, ctls, ctl_b, fxs, fx_b,
                  sums, sum_b, acts, stats, mode_rejects, state_limits, implicit, W, trace, row_every, snap_ctl,
                  snap_ctl_b, snap_fx, snap_fx_b, snap_cur, snap_k, work, scratch, n_snap):
    """Integrate from state ``Ys[Y]`` over the kernel's ``n_steps`` steps of ``p.run.dt``, steps chosen by error.

    ``p`` is this run's own parameter record (its ``run.dt`` is rewritten step by step; on entry it is
    the kernel's step, which the log rows use). ``cmd``, ``load``, ``faults``, ``log`` and ``events`` as
    run_kernel's. ``tol`` scales ``atol`` (per state, STATE
    order); ``h_min`` is the smallest step (switching points are located to it). Work arrays: ``Ys``
    (N_SLOTS STATE_DTYPE rows) with ``Yf`` its float64 view, ``M`` (N_SLOTS MEMO_DTYPE rows); the EMCU
    records ``ctls`` (2 CONTROLLER_DTYPE), ``fxs`` (2 FAULT_EFFECTS_DTYPE), ``sums`` (3 SUMMARY_DTYPE:
    ``sums[LIVE]`` is the run's summary), each with its byte view, and ``acts`` (2 x faults flags).
    ``stats`` (N_STATS) receives the counts, ``mode_rejects`` (N_MODES) how often each mode's switch
    rejected a step, ``state_limits`` which error coordinate set each step. ``implicit`` chooses the
    mechanics step (model/linear_implicit.py, work array ``W``; else the kernel's plant step); ``trace``
    as ``integrate``'s (0 rows: none). The log rows inside a step: every ``row_every``-th EMCU sample,
    their EMCU records kept in ``snap_ctl`` / ``snap_fx`` (with byte views), ``snap_cur``, ``snap_k``
    (emcu_pass). ``work`` (``N_WORK`` x at least max(STATE, N_MODES) floats), ``scratch`` (one log row the
    explicit plant step is handed; it writes none) and ``n_snap`` (one int) are the loop's own work arrays,
    allocated by ``integrate``: the loop runs without the runtime's reference counting (_nrt=False: its atomic
    increments and decrements on every array view and call were a sixth of the jam's run), so it allocates
    nothing. Returns 0, or 1 if the run diverged or the step control stalled (``sums[LIVE]`` then holds the
    time and the code).
    """
    dt_log = p.run.dt
    dt_c = p.control.dt_ctrl
    k_t = p.motor.k_t
    log_every = int(p.run.log_every)
    ctrl_every = int(p.derived.ctrl_every)
    T_block = p.noback.T_block
    i_g = p.gearbox.i
    t_end = n_steps * dt_log
    n_rows = n_steps // log_every + 1

    # ---------------------------------------------------------------- start, as run_chunk's fresh start
    s = Ys[Y]
    x_n0 = s.x_n
    for k in range(N_SLOTS):
        M[k].st_du = True; M[k].st_dl = True; M[k].st_ru = True; M[k].st_rl = True; M[k].st_br = True
        M[k].tl_stuck = True; M[k].x_n0 = x_n0
    ctl = ctls[LIVE]
    fx = fxs[LIVE]
    summary = sums[LIVE]
    active = acts[LIVE]
    ctl.v_cmd = cmd[0]; ctl.F_L = load[0]; ctl.v_f = cmd[0]; ctl.v_r = cmd[0]
    ctl.wf_rvdt = s.w_s; ctl.wf_mot = s.w_m / i_g
    ctl.t_cmd_brake = -1.0
    ctl.t_cmd_brake2 = -1.0
    ctl.b1 = p.run.brakes_initial > 0.5; ctl.b2 = ctl.b1
    fx.k_stop = p.ths.k_stop
    active[:] = False
    summary.brake1_time = 0.0 if ctl.b1 else -1.0
    summary.brake2_time = 0.0 if ctl.b2 else -1.0
    summary.det_time = -1.0
    summary.x_freeze = math.nan
    blk_u = False; blk_l = False
    stats[:] = 0.0
    stats[5] = math.inf
    mode_rejects[:] = 0.0
    state_limits[:] = 0.0
    status = 0
    h_next = dt_c
    t = 0.0
    k_next = 0                                   # next EMCU sample to tick
    j_log = 0                                    # next log row
    max_attempts = int(8.0 * log_every * dt_log / h_min) + 100
    work[:, :] = 0.0
    ec_half = work[0, :Yf.shape[1]]
    ec_big = work[1, :Yf.shape[1]]
    P0 = work[2, :N_DENSE]; V0 = work[3, :N_DENSE]; P1 = work[4, :N_DENSE]; V1 = work[5, :N_DENSE]
    acc = work[6, :N_DENSE]                      # accelerations of the last accepted step (the full step's prediction)
    last_located = work[7, :N_MODES]             # when each mode's switch was last located
    quiet_until = work[8, :N_MODES]              # a chattering mode is not located before this time
    window_start = work[9, :N_MODES]             # rejections each mode caused since this time
    window_rejects = work[10, :N_MODES]
    last_located[:] = -np.inf
    quiet_until[:] = -np.inf
    window_start[:] = -np.inf
    mode_1 = 0; mode_2 = 0; k_mid = 0; k_end = 0; cur_1 = 0.0; cur_2 = 0.0; q_cur2 = 0.0; q_load2 = 0.0
    n_snap[0] = 0
    # not located with the implicit mechanics (no force jumps there: module docstring): freewheels, ratcheting
    switch_mask = ~((1 << 2) | (1 << 3) | (1 << 14) | (1 << 15)) if implicit else -1

    while True:
        s = Ys[Y]
        # ------------------------------------------------------------ EMCU tick at a step boundary on a sample
        t_k = (k_next * ctrl_every) * dt_log
        if t_k == t:
            emcu_tick(p, ctl, fx, active, faults, cmd, load, k_next, t, s.th_m, s.w_m, s.th_s, s.w_s, s.x_s, s.x_n,
                      s.cur, events, summary)
            k_next += 1
            stats[9] += 1.0
        # ------------------------------------------------------------ observation: the kernel's row
        if j_log < n_rows and (j_log * log_every) * dt_log == t:
            blk_u, blk_l, code = _log_row(p, ctl, fx, s, M[Y], sums[FIG_BIG], log[j_log], t, dt_log, blk_u, blk_l,
                                          j_log == 0, T_block, events, summary)
            j_log += 1
            if code != 0:
                summary.fail_time = t
                summary.fail_code = code
                status = 1
                break
        if t >= t_end:
            break
        # ------------------------------------------------------------ one accepted step
        cut = math.inf                           # an EMCU decision inside: the step ends at that sample
        attempts = 0
        erred = False                            # an attempt of this step was rejected for its error
        _dense_from(s, P0, V0)
        _copy_slot(Yf, M, Y, START)
        while True:
            attempts += 1
            if attempts > max_attempts:          # the step control stalled: an error, never a verdict
                summary.fail_time = t
                summary.fail_code = STALLED
                stats[8] = h_next
                status = 1
                break
            t_stop = min(t_end, cut)
            rest = t_stop - t
            if h_next > h_max:
                h_next = h_max
            if h_next >= rest:
                tb = t_stop
            elif rest - h_next < 0.5 * h_min:    # no sliver left before the end: split what is left
                tb = t + 0.5 * rest
            else:
                tb = t + h_next
            h = tb - t
            tm = t + 0.5 * h
            if not (h > 0.0 and tm > t and tb > tm):   # no step left to take (or NaN): the control stalled
                attempts = max_attempts
                continue
            _emcu_copy(ctl_b, fx_b, sum_b, acts, LIVE, SNAP)
            # ---- one EMCU pass on the quadratic extrapolation of the last step's motion, split at the midpoint:
            # the full step and the two half steps receive the same torque and load, each over its own span
            for j in range(N_DENSE):
                V1[j] = V0[j] + acc[j] * h
                P1[j] = P0[j] + h * V0[j] + 0.5 * acc[j] * h * h
            n_snap[0] = 0
            c_t, q_cur, q_load, cur_1, k_mid = emcu_pass(p, ctl, fx, active, summary, events, cmd, load, faults, dt_log,
                                                         k_next, t, tm, t, h, P0, V0, P1, V1, s.cur, row_every,
                                                         ctl_b[LIVE], fx_b[LIVE], snap_ctl_b, snap_fx_b, snap_cur,
                                                         snap_k, n_snap)
            if c_t < 0.0:
                c_t, q_cur2, q_load2, cur_2, k_end = emcu_pass(p, ctl, fx, active, summary, events, cmd, load, faults,
                                                               dt_log, k_mid, tm, tb, t, h, P0, V0, P1, V1, cur_1,
                                                               row_every, ctl_b[LIVE], fx_b[LIVE], snap_ctl_b,
                                                               snap_fx_b, snap_cur, snap_k, n_snap)
            if c_t >= 0.0:
                _emcu_copy(ctl_b, fx_b, sum_b, acts, SNAP, LIVE)
                cut = c_t
                stats[10] += 1.0
                continue
            _copy_slot(Yf, M, Y, BIG)
            p.run.dt = h
            mode_b = _mechanics(p, ctl, fx, Ys[BIG], M[BIG], sums[FIG_BIG], scratch[0],
                                k_t * (q_cur + q_cur2) / h, load[min(k_end - 1, load.shape[0] - 1)], implicit, W)
            Ys[BIG].cur = cur_2
            _copy_slot(Yf, M, Y, HALF)
            p.run.dt = tm - t
            mode_1 = _mechanics(p, ctl, fx, Ys[HALF], M[HALF], summary, scratch[0], k_t * q_cur / (tm - t),
                                load[min(k_mid - 1, load.shape[0] - 1)], implicit, W)
            p.run.dt = tb - tm
            mode_2 = _mechanics(p, ctl, fx, Ys[HALF], M[HALF], summary, scratch[0], k_t * q_cur2 / (tb - tm),
                                load[min(k_end - 1, load.shape[0] - 1)], implicit, W)
            Ys[HALF].cur = cur_2
            stats[3] += 3.0
            # ---- switching points
            at_min = h < 1.5 * h_min * (1.0 + 1e-9)    # h_min, or the last sliver before the end (< 1.5 h_min)
            # a switch inside the second half shows only at the step's end: the contacts' modes of the end state
            # (of the two half steps: the extrapolated end is only taken where no mode changed)
            mode_e = state_mode(p, fx, Ys[HALF], M[HALF])
            diff = ((mode_b ^ mode_1) | (mode_1 ^ mode_2) | ((mode_2 ^ mode_e) & STATE_MODE_BITS)) & switch_mask
            located = 0
            for b in range(N_MODES):
                if (diff >> b) & 1:
                    if t < quiet_until[b]:             # chattering: keeps toggling, not located
                        quiet_until[b] = t + T_CHATTER
                        diff &= ~(1 << b)
                    elif at_min:
                        located |= 1 << b
            switched = diff != 0
            if switched and not at_min:
                stats[2] += 1.0
                for b in range(N_MODES):
                    if (diff >> b) & 1:
                        mode_rejects[b] += 1.0
                        if t - window_start[b] > T_CHATTER:
                            window_start[b] = t
                            window_rejects[b] = 0.0
                        window_rejects[b] += 1.0
                        if window_rejects[b] > MAX_REJECTS:   # toggles back and forth without settling
                            quiet_until[b] = t + T_CHATTER
                            stats[7] += 1.0
                _emcu_copy(ctl_b, fx_b, sum_b, acts, SNAP, LIVE)
                h_next = max(h_min, 0.25 * h)
                continue
            for b in range(N_MODES):
                if (located >> b) & 1:
                    if t - last_located[b] < T_CHATTER:
                        quiet_until[b] = t + T_CHATTER
                        stats[7] += 1.0
                    last_located[b] = t
            worst = -1
            n_acc = int(stats[0])
            if switched:
                stats[4] += 1.0
                _copy_slot(Yf, M, HALF, Y)             # at the switch: the two half steps as they are
                fac = 1.0
            else:
                # ---- error of the full step against the two half steps, and of the EMCU's prediction
                err = 0.0
                error_coordinates(p, fx, Yf, HALF, Ys[HALF], ec_half)
                error_coordinates(p, fx, Yf, BIG, Ys[BIG], ec_big)
                for j in range(Yf.shape[1]):
                    e = abs(ec_half[j] - ec_big[j]) / (tol * atol[j])
                    ec_big[j] = e                          # (kept for the trace)
                    if e > err:
                        err = e
                        worst = j
                # The EMCU read the extrapolated motion (its speed linear over the step): how far the motor speed
                # it read ends from the one the mechanics reached is the coupling's error, weighed as the motor
                # speed's own (the speed loop reads it; the monitors' thresholds are far coarser).
                e = abs(V1[0] - Ys[HALF].w_m) / (tol * atol[1])
                if e > err:
                    err = e
                    worst = -2
                if worst == -1:
                    worst = -3                             # no error at all (a state at rest)
                if not (err <= 1.0) and not at_min:      # (a NaN error is rejected too)
                    stats[1] += 1.0
                    erred = True
                    _emcu_copy(ctl_b, fx_b, sum_b, acts, SNAP, LIVE)
                    h_next = max(h_min, h * (0.2 if not (err < 25.0) else 0.9 / math.sqrt(err)))
                    continue
                for j in range(Yf.shape[1]):           # local extrapolation: second order
                    Yf[Y, j] = 2.0 * Yf[HALF, j] - Yf[BIG, j]
                Ys[Y].cur = cur_2                      # the current is exact per sample
                _copy_memo(M, HALF, Y)                 # the stick flags the half steps ended with
                fac = 2.0 if err < 1e-4 else min(2.0, 0.9 / math.sqrt(err))
                if erred:                              # no growth right after a rejection (Hairer's facmax = 1)
                    fac = min(fac, 1.0)
            # ---- accepted
            if worst >= 0:
                state_limits[worst] += 1.0
            elif worst == -2:
                stats[11] += 1.0
            if n_acc < trace.shape[0]:
                trace[n_acc, 0] = t
                trace[n_acc, 1] = h
                trace[n_acc, 2] = -1.0 if switched else worst
                trace[n_acc, 3] = attempts
                for j in range(min(Yf.shape[1], trace.shape[1] - 4)):
                    trace[n_acc, 4 + j] = 0.0 if switched else ec_big[j]
            # ---- the log rows inside the step, from the state interpolated at their samples
            for j in range(min(n_snap[0], n_rows - j_log)):
                t_r = (snap_k[j] * ctrl_every) * dt_log
                _interpolate(Yf, START, Y, SCRATCH, t_r - t, h)
                Ys[SCRATCH].cur = snap_cur[j]
                _copy_memo(M, Y, SCRATCH)
                blk_u, blk_l, code = _log_row(p, snap_ctl[j], snap_fx[j], Ys[SCRATCH], M[SCRATCH], sums[FIG_BIG],
                                              log[j_log], t_r, dt_log, blk_u, blk_l, j_log == 0, T_block, events,
                                              summary)
                j_log += 1
                if code != 0:
                    summary.fail_time = t_r
                    summary.fail_code = code
                    status = 1
                    break
            _dense_from(Ys[Y], P1, V1)
            for j in range(N_DENSE):
                acc[j] = (V1[j] - V0[j]) / h
            stats[9] += k_end - k_next
            k_next = k_end
            stats[0] += 1.0
            if h < stats[5]:
                stats[5] = h
            if h > stats[6]:
                stats[6] = h
            # a step cut short by the end or a decision keeps h_next unless it erred
            if h >= h_next * (1.0 - 1e-9) or fac < 1.0:
                h_next = max(h_min, h * fac)
            t = tb
            break
        if status != 0:
            break
    summary.status = status
    summary.frozen = 1.0 if (ctl.frozen and ctl.b1 and ctl.b2) else 0.0
    summary.steps = stats[0]
    p.run.dt = dt_log
    return status


def integrate(p, x0, cmd, load, faults, n_steps, log, events, summary, tol=DEFAULT_TOL, h_min=None, h_max=None,
              mechanics="implicit", trace=None):
    """Run ``run_multirate`` on a copy of ``p`` from state ``x0``; returns (status, solver counts, rejections by mode).

    ``log`` holds ``n_steps // run.log_every + 1`` rows as for run_kernel; ``summary`` is filled as
    run_kernel fills it. ``h_min`` defaults to the kernel's step / 8 (switching points located as
    finely as the dt/8 reference resolves them); ``h_max`` to the mechanics' own (``MECHANICS``).
    ``trace``, if given (rows x (4 + 25)), receives for each accepted step its start, length, the error
    coordinate that set it (-1 a located switch, -2 the EMCU's prediction, -3 no error at all), the attempts
    it took, and each error coordinate's weighed error (tools/bench_sim.py's "where the steps go" reads the
    counts; tests/test_solver.py checks the trace against them).
    """
    ctrl_every, log_every = int(p["derived"]["ctrl_every"]), int(p["run"]["log_every"])
    if log_every % ctrl_every != 0:
        raise ValueError(f"the adaptive solver logs at EMCU samples: solver.log_dt must be a multiple of "
                         f"control.dt_ctrl (log_every {log_every}, ctrl_every {ctrl_every} kernel steps)")
    if not (tol > 0.0 and math.isfinite(tol)):
        raise ValueError(f"solver tolerance must be a positive number, got {tol!r}")
    own = np.zeros(1, L.PARAMETER_DTYPE)
    own[0] = p
    dt = float(p["run"]["dt"])
    h_min = dt / 8.0 if h_min is None else float(h_min)
    if mechanics not in MECHANICS:
        raise ValueError(f"mechanics must be one of {', '.join(MECHANICS)}, got {mechanics!r}")
    implicit = mechanics == "implicit"
    h_max = MECHANICS[mechanics] if h_max is None else float(h_max)
    Ys = np.zeros(N_SLOTS, L.STATE_DTYPE)
    Ys[Y] = x0
    M = np.zeros(N_SLOTS, L.MEMO_DTYPE)
    ctls = np.zeros(2, L.CONTROLLER_DTYPE)
    fxs = np.zeros(2, L.FAULT_EFFECTS_DTYPE)
    sums = np.zeros(3, L.SUMMARY_DTYPE)
    acts = np.zeros((2, faults.shape[0]), dtype=np.bool_)
    ctrl_rows = log_every // ctrl_every          # EMCU samples per log row
    n_snap = int(math.ceil(h_max / (log_every * dt))) + 2   # log rows a step can hold
    snap_ctl = np.zeros(n_snap, L.CONTROLLER_DTYPE)
    snap_fx = np.zeros(n_snap, L.FAULT_EFFECTS_DTYPE)
    stats = np.zeros(N_STATS)
    mode_rejects = np.zeros(N_MODES)
    state_limits = np.zeros(len(L.STATE))
    status = run_multirate(own[0], cmd, load, faults, n_steps, log, events, float(tol), h_min, h_max, ATOL_VECTOR, Ys,
                           Ys.view(np.float64).reshape(N_SLOTS, -1), M, ctls, ctls.view(np.uint8).reshape(2, -1), fxs,
                           fxs.view(np.uint8).reshape(2, -1), sums, sums.view(np.uint8).reshape(3, -1), acts, stats,
                           mode_rejects, state_limits, implicit, work_array(),
                           np.zeros((0, 4)) if trace is None else trace,
                           ctrl_rows, snap_ctl, snap_ctl.view(np.uint8).reshape(n_snap, -1), snap_fx,
                           snap_fx.view(np.uint8).reshape(n_snap, -1), np.zeros(n_snap), np.zeros(n_snap, np.int64),
                           np.zeros((N_WORK, max(len(L.STATE), N_MODES))), np.zeros(1, log.dtype),
                           np.zeros(1, np.int64))
    # A log row inside a step is written (with its ratchet events) once the step is accepted, after the EMCU
    # events of the whole step: the events in time order (stable: at one sample the tick's come first, as in
    # the kernel).
    n_ev = int(sums[LIVE]["n_events"])
    order = np.argsort(events[:n_ev, 0], kind="stable")
    events[:n_ev] = events[:n_ev][order]
    for name in L.SUMMARY_DTYPE.names:
        summary[name] = sums[LIVE][name]
    counts = {name: float(v) for name, v in zip(STATS, stats)}
    by_mode = {name: int(v) for name, v in zip(MODES, mode_rejects) if v > 0}
    counts["error set by"] = {name: int(v) for name, v in zip(ERROR_COORDINATES, state_limits) if v > 0}
    return int(status), counts, by_mode
