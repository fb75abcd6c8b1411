"""A plain-Python, continuous right-hand side of the THSA drive train, for ``scipy.integrate.solve_ivp``.

This is an independent transcription of the equations of ``model/drivetrain.py`` (the compiled
fixed-step kernel), written to check the kernel against a variable-step, error-controlled stiff
integrator (LSODA) and to show what such an integrator costs on this system. It reads the same flat
SI parameter record and the same initial equilibrium (``model.simulator.build_parameters`` and
``initial_state``) and calls the components' pure-Python versions (``.py_func`` of the numba
dispatchers) wherever a component is a force law: the load path of eq. (7), the ElastoBacklash
contacts of the secondary path, the gear mesh with its torque limiter, the Stribeck law of eq. (10),
the pawl contact of eq. (8)-(9) and the ball contact forces of eq. (1) (``ball_step`` with a zero
step returns the eq. (1) forces at the current state). Same bodies, same forces, same signs:
motor shaft (both rotors, POBs), mesh and torque limiter, screw rotation and axial motion, balls,
nut + THS, upper gimbal, both ratchet wheels with friction disks, freewheel friction and pawls,
motor current, EMCU speed and current loops, monitor speed filters.

What differs from the kernel, and why (the kernel's discrete elements made ODE-friendly):

- Friction (no-back disks, freewheel friction T_rw, POBs): the kernel's elasto-plastic
  reset-integrator becomes a bristle ODE state (the elasto-plastic model of Dupont et al. 2002, a
  Dahl-type bristle with a stick zone): dF/dt = k v (1 - alpha(s)) with s = F sgn(v) / F_ss(v),
  alpha = 0 below s = ``S_BREAKAWAY`` and rising smoothly to 1 at s = 1, and F_ss the Stribeck
  steady friction (mu_s |N| at rest, as the kernel's static limit). The applied torque is
  F + c dF/dt / k (the kernel's F + c v while stuck, F while sliding). Where the limit shrinks under
  a stuck bristle (normal force falling) the kernel clips F at once; here the excess relaxes with
  time constant ``TAU_PROJECT``; a disk without normal force (limit under ``F_MIN``) relaxes its
  bristle to zero. Holding is exact in both: under a constant load below breakaway v = 0 is an
  equilibrium.
- EMCU loops: evaluated continuously (PI integrators and command shaping as ODE states), where the
  kernel samples them every dt_ctrl = 0.1 ms and holds the output (zero-order hold, about half a
  sample of extra delay in the 3000 rad/s current loop). Its effect on the paper's indexes is
  small: as the kernel's step shrinks (dt/8) its E_vmax converges to within 0.05 % of this
  reference's, so the 0.3-0.4 % E_vmax difference at the default dt is the kernel's first-order
  step error at the contact transients where the peak error occurs. The acceleration limit of
  the command shaper (dead-beat per sample in the kernel) is a rate-limited first-order tracker
  with time constant dt_ctrl.
- Pawl tooth reference: a projected state. The state is the pawl approach p = theta - ref
  (upper; ref - theta for the lower); while the wheel ratchets in its free direction p stops at
  -clearance, as the kernel's reference "follows the wheel": dp/dt = omega * min(1, (p + clearance)
  / ``P_LAYER``) in the free direction, a boundary layer instead of a clamp.
- Torque-limiter hub: massless in both; its slip rate (k_g delta + d_g (rate - slip) = T_tl) is the
  ODE for the slip angle (the kernel integrates the same rate by explicit Euler).
- Gear efficiency: the kernel switches between 1/eta and eta on the sign of T * omega_m; here the
  switch is blended over |omega_m| < ``W_EFF_BAND`` (0.01 rad/s of motor, 0.3 um/s of trim) so the
  right-hand side stays continuous through a reversal under load. (A 0.5 rad/s band was visibly
  wrong: it mixes the two efficiencies while the motor creeps, 0.6 A instead of 0.37 A.)
- Coordinates: relative where the forces read differences of large numbers (mesh deflection
  instead of the motor angle, ball contact deflections instead of the ball and nut positions,
  pawl approach instead of the wheel angle), so the solver's error control acts on the quantities
  the forces depend on. This changes no equation.
- Why continuous and not clamped: a clamp-style projection (p reset to -clearance) and a friction
  law that switches on the sign of F when the normal force is zero make Filippov sliding modes;
  LSODA then collapses to ~2e-8 s steps. Measured while this module was written: 5.2 took 46 s
  and 5.1 did not finish in 15 min; with the forms above both take well under a second. The
  regularisation constants do not drive the results: S_BREAKAWAY 0.8 / 0.97, TAU_PROJECT 1e-5 s
  or P_LAYER 1e-5 rad move no paper index by more than 0.05 % (tools/bench_sim.py prints this).
- Scope: nominal runs (drive on or off, brakes released or engaged from t = 0), in which the torque
  limiter never slips, so its breakout hysteresis (effect torque_limiter_breakout) is not
  transcribed. Fault injection,
  monitor detection and brake engagement after a detection (discrete, latched events) are not
  transcribed: a scenario with faults is rejected. Runs with the brakes engaged agree with the
  kernel but are slow where the motor torque sits at the POBs' limit (stick-slip of the very light
  motor shaft on the brake bristle): 1 s of trimming at the current limit into engaged brakes
  took about 230 s.

``integrate(cfg, scenario)`` runs solve_ivp and returns a :class:`model.result.SimResult` sampled at
the kernel's log period, with the same channels and ratchet switching events, so
``verification.metrics`` reads both the same way.
"""
from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from thsa_verify.model import layout as L
from thsa_verify.model.components.contact import backlash_contact
from thsa_verify.model.components.friction import stribeck
from thsa_verify.model.components.gearbox import mesh_and_limiter
from thsa_verify.model.components.load_path import load_path_forces
from thsa_verify.model.components.noback import pawl_lower, pawl_upper
from thsa_verify.model.components.screw_nut import ball_step
from thsa_verify.model.params import Config
from thsa_verify.model.profiles import sample
from thsa_verify.model.result import SimResult
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import build_parameters, initial_state

# Pure-Python versions of the compiled component functions.
_load_path = load_path_forces.py_func
_contact = backlash_contact.py_func
_stribeck = stribeck.py_func
_mesh = mesh_and_limiter.py_func
_pawl_u = pawl_upper.py_func
_pawl_l = pawl_lower.py_func
_ball = ball_step.py_func

S_BREAKAWAY = 0.9      # bristle: fraction of the steady friction below which the contact purely sticks
TAU_PROJECT = 1e-4     # s, relaxation of a bristle force above its limit
F_MIN = 1e-3           # N*m, friction limit below which a bristle is relaxed to zero (unloaded disk)
P_LAYER = 1e-4         # rad, boundary layer in which the pawl approach stops at -clearance
W_EFF_BAND = 0.01      # rad/s of motor speed, blend of the gear efficiency's power-flow switch

STATE = ("th_s", "w_s", "d_g", "w_m", "phi", "p_u", "w_u", "p_l", "w_l", "x_s", "v_s", "x_g", "v_g",
         "e_1", "e_2", "v_b", "v_n", "cur", "F_du", "F_dl", "F_ru", "F_rl", "F_br", "v_r", "v_f",
         "w_int", "i_int", "wf_rvdt", "wf_mot")
N = len(STATE)
IX = {name: j for j, name in enumerate(STATE)}


def _bristle(F, v, k, c, f_ss, s_ba, tau):
    """Elasto-plastic bristle: return (dF/dt, friction torque/force transmitted by the contact).

    ``F`` bristle force, ``v`` relative velocity, ``k`` presliding stiffness, ``c`` bristle damping,
    ``f_ss`` steady sliding friction at |v| (static limit at v = 0), ``s_ba`` breakaway fraction,
    ``tau`` relaxation time of a force above the limit.
    """
    if f_ss <= F_MIN:                       # no normal force: the contact transmits nothing
        return -F / tau, F
    s = (F if v > 0.0 else -F if v < 0.0 else 0.0) / f_ss
    if s <= s_ba:
        a = 0.0
    elif s >= 1.0:
        a = 1.0
    else:
        a = 0.5 + 0.5 * math.sin(math.pi * (s - 0.5 * (1.0 + s_ba)) / (1.0 - s_ba))
    slide = k * v * (1.0 - a)
    excess = abs(F) - f_ss
    dF = slide - (math.copysign(excess, F) / tau if excess > 0.0 else 0.0)
    return dF, F + c * slide / k


def _clip(x, lo, hi):
    return lo if x < lo else hi if x > hi else x


class Reference:
    """The drive train as an ODE: ``rhs(t, y)`` for solve_ivp, ``observe(t, y)`` for the channels."""

    def __init__(self, cfg: Config, scenario: Scenario, s_breakaway: float = S_BREAKAWAY,
                 tau_project: float = TAU_PROJECT, p_layer: float = P_LAYER, w_eff_band: float = W_EFF_BAND):
        self.s_ba, self.tau, self.p_layer, self.w_eff_band = s_breakaway, tau_project, p_layer, w_eff_band
        if scenario.faults:
            raise ValueError("the solve_ivp reference covers nominal runs only (no fault injection)")
        # The kernel's step does not enter the ODE; pass the EMCU period so any dt_ctrl is accepted.
        p, self.design = build_parameters(cfg, cfg.effective("control.dt_ctrl"), scenario.drive,
                                          scenario.brakes_engaged, scenario.monitors)
        self.p = p
        self.cfg = cfg
        self.scenario = scenario
        mo, br, gb, nb, sc, lp, d = (p["motor"], p["brake"], p["gearbox"], p["noback"], p["screw"], p["load_path"],
                                     p["derived"])
        self.J_M, self.fv, self.k_t, self.k_e = float(d["J_M"]), float(d["fv_total"]), float(mo["k_t"]), float(mo["k_e"])
        self.R_s, self.L_s, self.U_dc, self.I_max = float(mo["R_s"]), float(mo["L_s"]), float(mo["U_dc"]), float(mo["I_max"])
        self.i_g, self.k_g, self.d_g, self.eta, self.T_tl = (float(gb["i"]), float(gb["k_g"]), float(gb["d_g"]),
                                                             float(gb["eta"]), float(gb["T_tl"]))
        self.hb_g = float(d["half_backlash_g"])
        self.F_p, self.J_rw, self.T_rw, self.k_p, self.d_p, self.w_st = (float(nb["F_p"]), float(nb["J_rw"]),
                                                                          float(nb["T_rw"]), float(nb["k_p"]),
                                                                          float(nb["d_p"]), float(nb["omega_st"]))
        self.mu_s, self.mu_c, self.clearance, self.T_block, self.k_disk = (float(nb["mu_s"]), float(nb["mu_c"]),
                                                                           float(nb["clearance"]), float(nb["T_block"]),
                                                                           float(nb["k_stick"]))
        self.R_e, self.f_c, self.m_b, self.J_s = float(sc["R_e"]), float(sc["f_c"]), float(sc["m_b"]), float(sc["J_s"])
        self.k_sn, self.d_sn, self.b_sn, self.v_sn = (float(sc["k_sn"]), float(sc["d_sn"]), float(sc["b_sn"]),
                                                      float(sc["v_slide"]))
        self.k_ds, self.d_ds, self.d_pb, self.k_pu, self.k_pl, self.b_pb = (float(lp[k]) for k in (
            "k_ds", "d_ds", "d_pb", "k_p_u", "k_p_l", "b_pb"))
        self.b_rn, self.b_tb, self.m_st, self.m_ug = (float(lp[k]) for k in ("b_rn", "b_tb", "m_st", "m_ug"))
        self.k_att, self.d_att, self.k_sec, self.d_sec = (float(lp[k]) for k in ("k_att", "d_att", "k_sec", "d_sec"))
        self.m_hs = float(p["ths"]["m_hs"])
        self.Kp_i, self.Ki_i, self.Kp_w, self.Ki_w = float(d["Kp_i"]), float(d["Ki_i"]), float(d["Kp_w"]), float(d["Ki_w"])
        ct = p["control"]
        self.tau_cmd, self.a_cmd, self.dt_c = float(ct["tau_cmd"]), float(ct["a_cmd"]), float(ct["dt_ctrl"])
        self.tau_f = float(p["monitor"]["speed_filter_tau"])
        self.drive_on = p["run"]["drive_on"] > 0.5
        self.lim_br = 2.0 * float(br["T_POB"]) if p["run"]["brakes_initial"] > 0.5 else 0.0
        self.sa, self.ca = float(d["sin_alpha"]), float(d["cos_alpha"])
        self.a_th = float(d["a_th"])                 # eq. (3): screw rotation -> normal displacement
        self.a_x = float(d["a_x"])                   # eq. (3): axial -> normal displacement
        self.l2pi = float(d["l2pi"])
        self.w_per_v = float(d["w_per_v"])
        self.c_disk = float(d["c_disk"])
        self.k_br = float(br["k_stick"])             # POB presliding stiffness
        self.c_br = float(d["c_br"])
        # Inputs on the EMCU sample grid, exactly as the kernel receives them; linear in between.
        n_ctrl = int(round(scenario.duration_s / self.dt_c)) + 1
        t_ctrl = np.arange(n_ctrl) * self.dt_c
        self.cmd = sample(scenario.command, t_ctrl, 1e-3, scenario.duration_s).tolist()
        self.load = sample(scenario.load, t_ctrl, 1.0, scenario.duration_s).tolist()
        # Initial state from the kernel's static equilibrium, in this module's coordinates.
        x0 = initial_state(p, float(self.load[0]), scenario.initial_gap_fraction, scenario.initial_mesh)
        self.x0 = x0
        y0 = np.zeros(N)
        ds0 = self.a_th * x0["th_s"] + self.a_x * x0["x_s"]
        y0[IX["th_s"]] = x0["th_s"]
        y0[IX["w_s"]] = x0["w_s"]
        y0[IX["d_g"]] = x0["th_m"] / self.i_g - x0["th_s"] - x0["phi"]
        y0[IX["w_m"]] = x0["w_m"]
        y0[IX["phi"]] = x0["phi"]
        y0[IX["p_u"]] = x0["th_u"] - x0["ref_u"]
        y0[IX["w_u"]] = x0["w_u"]
        y0[IX["p_l"]] = x0["ref_l"] - x0["th_l"]
        y0[IX["w_l"]] = x0["w_l"]
        for name in ("x_s", "v_s", "x_g", "v_g", "v_n", "v_b", "cur", "F_du", "F_dl", "F_ru", "F_rl", "F_br"):
            y0[IX[name]] = x0[name]
        y0[IX["e_1"]] = x0["d_b"] - ds0
        y0[IX["e_2"]] = self.a_x * x0["x_n"] - x0["d_b"]
        y0[IX["v_r"]] = y0[IX["v_f"]] = self.cmd[0]
        y0[IX["wf_rvdt"]] = x0["w_s"]
        y0[IX["wf_mot"]] = x0["w_m"] / self.i_g
        self.y0 = y0
        self.x_n0 = float(x0["x_n"])
        self.nfev = 0

    # ------------------------------------------------------------------ inputs
    def inputs(self, t):
        """(speed command m/s, load force N) at time t, linear between the EMCU samples."""
        u = t / self.dt_c
        k = int(u)
        last = len(self.cmd) - 1
        if k >= last:
            return self.cmd[last], self.load[last]
        if k < 0:
            return self.cmd[0], self.load[0]
        f = u - k
        return (self.cmd[k] + f * (self.cmd[k + 1] - self.cmd[k]),
                self.load[k] + f * (self.load[k + 1] - self.load[k]))

    # ------------------------------------------------------------------ equations
    def evaluate(self, t, y, obs=None):
        """Time derivative of the state (list); fills ``obs`` with the kernel's log channels if given."""
        (th_s, w_s, d_g, w_m, phi, p_u, w_u, p_l, w_l, x_s, v_s, x_g, v_g, e_1, e_2, v_b, v_n, cur,
         F_du, F_dl, F_ru, F_rl, F_br, v_r, v_f, w_int, i_int, wf_rvdt, wf_mot) = y
        i_g = self.i_g
        v_cmd, F_L = self.inputs(t)

        # EMCU: command shaping, speed PI (motor speed), current PI, continuous (see module docstring).
        dv_r = (v_cmd - v_r) / self.dt_c
        if self.a_cmd > 0.0:
            dv_r = _clip(dv_r, -self.a_cmd, self.a_cmd)
        if self.tau_cmd > 0.0:
            dv_f = (v_r - v_f) / self.tau_cmd
            v_use = v_f
        else:
            dv_f = 0.0
            v_use = v_r
        if self.drive_on:
            e_w = v_use * self.w_per_v - w_m
            o_w = self.Kp_w * e_w + w_int
            i_ref = _clip(o_w, -self.I_max, self.I_max)
            dw_int = 0.0 if ((o_w > self.I_max and e_w > 0.0) or (o_w < -self.I_max and e_w < 0.0)) else self.Ki_w * e_w
            e_i = i_ref - cur
            o_i = self.Kp_i * e_i + i_int
            u = _clip(o_i, -self.U_dc, self.U_dc)
            di_int = 0.0 if ((o_i > self.U_dc and e_i > 0.0) or (o_i < -self.U_dc and e_i < 0.0)) else self.Ki_i * e_i
            dcur = (u - self.R_s * cur - self.k_e * w_m) / self.L_s
        else:
            dw_int = di_int = dcur = 0.0
        T_em = self.k_t * cur

        # Gearbox mesh and torque limiter (massless hub: the slip rate is algebraic).
        T_tl, phidot = _mesh(d_g, w_m / i_g - w_s, self.hb_g, self.k_g, self.d_g, self.T_tl)
        lam = 0.5 * (1.0 + math.tanh((w_m if T_tl > 0.0 else -w_m) / self.w_eff_band))   # 1: motor drives
        T_mot = T_tl / i_g * (lam / self.eta + (1.0 - lam) * self.eta)

        # Load paths (eq. 7), secondary paths, attachment.
        x_rel = x_s - x_g
        v_rel = v_s - v_g
        F_lp, N_u, N_l, C_u, C_l = _load_path(x_rel, v_rel, self.F_p, self.k_ds, self.d_ds, self.k_pu, self.k_pl,
                                              self.b_pb, self.d_pb)
        F_tb = _contact(x_s, v_s, self.b_tb, self.k_sec, self.d_sec)[0]
        F_att = self.k_att * x_g + self.d_att * v_g

        # Ball screw-nut (eq. 1-6): eq. (1) forces at the current state (ball_step with a zero step).
        vds = self.a_th * w_s + self.a_x * v_s
        vdn = self.a_x * v_n
        F_bs, F_nb = _ball(e_1, v_b, 0.0, vds, e_1 + e_2, vdn, self.m_b, self.k_sn, self.d_sn, self.b_sn, 0.0)[2:]
        v_t = self.R_e * self.ca * w_s + self.sa * (v_n - v_s)
        lim_sn = self.f_c * 0.5 * (abs(F_bs) + abs(F_nb))
        F_snt = lim_sn * math.tanh(v_t / self.v_sn)
        e_rn = (e_1 + e_2) / self.a_x            # = x_n - x_s - theta_s l_s / 2 pi (a_th / a_x = l_s / 2 pi)
        de_rn = v_n - v_s - w_s * self.l2pi
        F_rn = _contact(e_rn, de_rn, self.b_rn, self.k_sec, self.d_sec)[0]

        # No-back (eq. 8-10): friction disks, freewheel friction, pawls.
        v_du = w_s - w_u
        dF_du, T_du = _bristle(F_du, v_du, self.k_disk, self.c_disk,
                               _stribeck(v_du, N_u, self.mu_s, self.mu_c, self.w_st), self.s_ba, self.tau)
        v_dl = w_s - w_l
        dF_dl, T_dl = _bristle(F_dl, v_dl, self.k_disk, self.c_disk,
                               _stribeck(v_dl, N_l, self.mu_s, self.mu_c, self.w_st), self.s_ba, self.tau)
        dF_ru, T_ru = _bristle(F_ru, w_u, self.k_disk, self.c_disk, self.T_rw, self.s_ba, self.tau)
        dF_rl, T_rl = _bristle(F_rl, w_l, self.k_disk, self.c_disk, self.T_rw, self.s_ba, self.tau)
        c = self.clearance
        T_cu = _pawl_u(p_u if p_u > -c else -c, w_u, 0.0, c, self.k_p, self.d_p)[0]
        T_cl = _pawl_l(-p_l if p_l > -c else c, w_l, 0.0, c, self.k_p, self.d_p)[0]
        # Projected pawl approach: it stops at -clearance while the wheel ratchets the free way
        # (a boundary layer P_LAYER wide keeps the right-hand side continuous there).
        dp_u = w_u if w_u >= 0.0 else w_u * _clip((p_u + c) / self.p_layer, 0.0, 1.0)
        dp_l = -w_l if w_l <= 0.0 else -w_l * _clip((p_l + c) / self.p_layer, 0.0, 1.0)

        # Power-off brakes.
        if self.lim_br > 0.0:
            dF_br, T_br = _bristle(F_br, w_m, self.k_br, self.c_br, self.lim_br, self.s_ba, self.tau)
        else:
            dF_br, T_br = 0.0, 0.0

        # Equations of motion.
        dw_m = (T_em - self.fv * w_m - T_mot - T_br) / self.J_M
        dw_s = (T_tl + F_bs * self.a_th - T_du - T_dl - F_snt * self.R_e * self.ca + F_rn * self.l2pi) / self.J_s
        dw_u = (T_du - T_ru + T_cu) / self.J_rw
        dw_l = (T_dl - T_rl + T_cl) / self.J_rw
        dv_s = (F_lp + F_bs * self.a_x + F_snt * self.sa - F_tb + F_rn) / self.m_st
        dv_g = (-F_lp - F_att) / self.m_ug
        dv_n = (-F_nb * self.a_x - F_snt * self.sa - F_rn - F_L) / self.m_hs
        dv_b = (F_nb - F_bs) / self.m_b

        # Monitor speed filters.
        dwf_rvdt = (w_s - wf_rvdt) / self.tau_f
        dwf_mot = (w_m / i_g - wf_mot) / self.tau_f

        if obs is not None:
            rpm = 60.0 / (2.0 * math.pi)
            x_n = self.l2pi * th_s + x_s + e_rn
            obs.update({"t": t, "speed_cmd_mm_s": v_cmd * 1e3, "trim_speed_mm_s": v_n * 1e3, "load_force_N": F_L,
                        "motor_current_A": -cur, "motor_speed_rpm": w_m * rpm, "rvdt_speed_rpm": w_s * rpm,
                        "nut_position_mm": (x_n - self.x_n0) * 1e3, "lvdt_secondary_mm": x_s * 1e3,
                        "lvdt_nut_mm": e_rn * 1e3,
                        "ratchet_upper_blocked": 1.0 if abs(T_cu) > self.T_block else 0.0,
                        "ratchet_lower_blocked": 1.0 if abs(T_cl) > self.T_block else 0.0,
                        "noback_upper_torque_Nm": T_du, "noback_lower_torque_Nm": T_dl, "motor_torque_Nm": T_em,
                        "torque_limiter_slip_deg": math.degrees(phi), "primary_path_force_N": F_lp,
                        "secondary_path_force_N": -F_tb + F_rn, "brake_engaged": 2.0 if self.lim_br > 0.0 else 0.0,
                        "screw_torque_Nm": T_tl, "noback_axial_mm": x_rel * 1e3, "noback_upper_normal_N": N_u,
                        "noback_lower_normal_N": N_l, "frozen": 0.0, "speed_discrepancy_rpm": abs(wf_rvdt - wf_mot) * rpm,
                        "screw_axial_mm": x_s * 1e3, "speed_ref_mm_s": v_use * 1e3})

        return [w_s, dw_s, w_m / i_g - w_s - phidot, dw_m, phidot, dp_u, dw_u, dp_l, dw_l, v_s, dv_s, v_g, dv_g,
                v_b - vds, vdn - v_b, dv_b, dv_n, dcur, dF_du, dF_dl, dF_ru, dF_rl, dF_br, dv_r, dv_f,
                dw_int, di_int, dwf_rvdt, dwf_mot]

    def rhs(self, t, y):
        self.nfev += 1
        return self.evaluate(t, y.tolist())

    def observe(self, t, y):
        obs = {}
        self.evaluate(t, list(y), obs)
        return obs

    def tolerances(self, rtol=1e-6):
        """Absolute tolerances per state, scaled to what each state's forces resolve."""
        scale = {"th_s": 1e-6, "w_s": 1e-5, "d_g": 1e-7, "w_m": 1e-3, "phi": 1e-7, "p_u": 1e-7, "w_u": 1e-5,
                 "p_l": 1e-7, "w_l": 1e-5, "x_s": 1e-9, "v_s": 1e-7, "x_g": 1e-10, "v_g": 1e-7, "e_1": 1e-10,
                 "e_2": 1e-10, "v_b": 1e-7, "v_n": 1e-7, "cur": 1e-4, "F_du": 1e-3, "F_dl": 1e-3, "F_ru": 1e-4,
                 "F_rl": 1e-4, "F_br": 1e-4, "v_r": 1e-8, "v_f": 1e-8, "w_int": 1e-5, "i_int": 1e-4,
                 "wf_rvdt": 1e-5, "wf_mot": 1e-5}
        return rtol, np.array([scale[name] for name in STATE])


def _ratchet_events(t, blk_u, blk_l):
    """Switching events as the kernel records them: at the first log sample whose state differs."""
    events = []
    for k in range(1, len(t)):
        if blk_u[k] != blk_u[k - 1]:
            events.append((float(t[k]), "upper_blocked" if blk_u[k] > 0.5 else "upper_free", 0.0))
        if blk_l[k] != blk_l[k - 1]:
            events.append((float(t[k]), "lower_blocked" if blk_l[k] > 0.5 else "lower_free", 0.0))
    return events


def integrate(cfg: Config, scenario: Scenario, t_end: float | None = None, method: str = "LSODA",
              rtol: float = 1e-6, max_step: float = np.inf, **regularisation) -> SimResult:
    """Integrate the reference with ``solve_ivp`` up to ``t_end`` (default: the scenario's duration).

    The inputs are those of the full scenario (a shorter ``t_end`` truncates the run, it does not
    change the profiles). The result is sampled at the kernel's log period; ``wall_s`` is the
    solve_ivp wall time and ``summary`` holds the solver's statistics (nfev, njev, nlu, status).
    ``regularisation``: keyword arguments of :class:`Reference` (s_breakaway, tau_project, p_layer,
    w_eff_band).
    """
    ref = Reference(cfg, scenario, **regularisation)
    t_end = float(scenario.duration_s if t_end is None else t_end)
    log_dt = cfg.solver["log_dt"].si
    n_log = int(round(t_end / log_dt)) + 1
    t_eval = np.arange(n_log) * log_dt
    t_eval[-1] = min(t_eval[-1], t_end)
    rtol, atol = ref.tolerances(rtol)
    start = time.perf_counter()
    sol = solve_ivp(ref.rhs, (0.0, t_end), ref.y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    max_step=max_step)
    wall = time.perf_counter() - start
    if sol.status < 0:
        raise RuntimeError(f"solve_ivp ({method}) failed at t <= {t_end:g} s: {sol.message}")
    rows = [ref.observe(sol.t[k], sol.y[:, k]) for k in range(sol.t.size)]
    channels = {name: np.array([r[name] for r in rows]) for name in L.CHANNELS}
    events = _ratchet_events(channels["t"], channels["ratchet_upper_blocked"], channels["ratchet_lower_blocked"])
    summary = {"status": float(sol.status), "nfev": float(sol.nfev), "njev": float(sol.njev),
               "nlu": float(sol.nlu), "rhs_calls": float(ref.nfev)}
    return SimResult(t=channels["t"], channels=channels, events=events, summary=summary, sim_time_s=t_end,
                     wall_s=wall, dt=float("nan"), config_name=cfg.name, config_fingerprint=cfg.fingerprint(),
                     speed_loop=ref.design.as_dict(), faults=[])
