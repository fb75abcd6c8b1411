"""A second, independently written test rig: a lumped THSA model from the paper, integrated by scipy.

Written from the paper (sections 2-3, Table 2) without the project's model (nothing of
``thsa_verify.model`` is imported, and it is not ``model/ivp_reference.py``). It makes other
modelling choices than the diagnosing kernel, as a real rig would differ from any model of it:

- one rigid rotating body: motor rotors, gearbox and screw reflected to the motor shaft (no gear
  compliance); the gear efficiency acts on the transmitted torque by the direction of power flow;
- an ideal current source (the current loop taken as instantaneous), saturated at I_max;
- the speed loop a textbook PI on the motor speed, designed for crossover and phase margin on the
  rigid inertia (section 2 "EMCU"), behind a rate limiter on the speed command;
- the no-back (section 3.3, Table 1, Fig. 6): the ratchet that blocks the current direction of
  rotation makes its friction disk slip (eq. 10 with Coulomb mu_c, a tanh of the screw speed for the
  sign); the disk's contact force is the preload-sharing of Fig. 6; the pawl circumferential
  clearance (eqs. 8-9) is a play operator on the screw angle: after a reversal the ratchet turns with
  the screw until its pawl catches; at standstill the blocked ratchet's disk holds the screw by
  stiction (section 3.3, Fig. 7 (a): "the load torque ... is balanced by the stiction friction torque
  produced by the upper friction disks"), a Karnopp stick band of the screw speed in which the screw
  is held while the torque on it stays within the disks' Coulomb capacity (the Stribeck rise of eq. 10
  is a candidate of the diagnosis that this rig does not have, so its static level is the Coulomb one);
- the ball screw-nut's Coulomb friction (eqs. 5-6) as a torque on the screw: the ball contact force that
  carries the axial load F is F / (cos(alpha) sin(beta)), its friction f_c times that acts along the helix,
  so T_s gains f_c |F| R_e / sin(beta), against the screw's rotation (a tanh of the screw speed);
- a viscous loss on the motor shaft, n_rotors f_v per rad/s (Table 2's f_v is per rotor);
- the load path (eq. 7 without backlash): quasi-static compliance of the disk springs and no-back
  stiffness in parallel, in series with the ball contacts (eqs. 1, 3); the trim speed is the screw-driven nut speed less the load path's deflection
  rate;
- the record: 1 kHz output of a variable-step Runge-Kutta solution (solve_ivp, RK45), white and
  AR(1) sensor noise, sensor gain and offset, the recorded command and load leading the realised ones.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.signal import lfilter

TWO_PI = 2.0 * math.pi


@dataclass
class LumpedRig:
    """Table 2 values (SI) unless noted; the assumed ones say why."""

    J_m: float = 1.8e-4            # kg m^2, Table 2; two rotors on the shaft (section 2, torque summing)
    n_rotors: int = 2
    k_t: float = 0.38              # N m/A, Table 2
    I_max: float = 15.0            # A, Table 2
    i: float = 65.61               # Table 2
    eta: float = 0.66              # assumed: gear efficiency of this rig (the paper gives none)
    J_s: float = 0.1               # kg m^2, Table 2
    J_rw: float = 3.0e-3           # kg m^2, Table 2 (each ratchet wheel turns with the screw when bonded)
    m_hs: float = 350.0            # kg, Table 2 (THS mass reflected at the nut)
    l_s: float = 0.012             # m, Table 2 (screw lead)
    R_e: float = 0.055             # m, Table 2 (contact radius)
    F_p: float = 500.0             # N, Table 2 (disk-spring preload)
    mu_c: float = 4.5e-3           # m, Table 2 (Coulomb no-back friction x radius)
    T_rw: float = 0.5              # N m, Table 2 (freewheeling friction torque)
    k_ds: float = 1.5e6            # N/m, Table 2
    k_p: float = 6.0e7             # N/m, between Table 2's k_p,u and k_p,l
    k_sn: float = 5.0e8            # N/m, Table 2: ball contact stiffness (normal direction, eq. 1)
    beta_deg: float = 45.0         # Table 2: contact angle
    omega_c: float = 120.0         # rad/s: this rig's speed-loop crossover (assumed)
    pm_deg: float = 62.0           # deg: this rig's design phase margin (assumed)
    a_cmd: float = 0.026           # m/s^2: command rate limit (assumed, as the EMCU's)
    w_eps: float = 0.02            # rad/s of the screw: sign regularisation of the disk friction, and the
                                   # Karnopp stick band (|w_s| below it and the torque within capacity: held)
    tau_stick: float = 1e-3        # s: assumed, how fast a held screw's residual speed decays (Karnopp)
    clearance_deg: float = 0.0     # pawl circumferential clearance, screw angle (hidden effect when > 0)
    f_c: float = 0.0               # ball screw-nut Coulomb friction factor, eq. (5) (hidden effect when > 0)
    f_v: float = 0.0               # N m s/rad per rotor: motor viscous loss (Table 2: 3e-4; 0 = none)

    @property
    def J_eq(self) -> float:
        """Inertia at the motor shaft: rotors + (screw, ratchets, THS through the lead) / i^2."""
        screw = self.J_s + 2 * self.J_rw + self.m_hs * (self.l_s / TWO_PI) ** 2
        return self.n_rotors * self.J_m + screw / self.i ** 2

    def pi_gains(self) -> tuple[float, float]:
        """PI C = Kp (1 + wi/s) on k_t/(J s): crossover omega_c, phase margin pm -> wi = wc tan(90 - pm)."""
        wi = self.omega_c * math.tan(math.radians(90.0 - self.pm_deg))
        kp = self.J_eq * self.omega_c / (self.k_t * math.hypot(1.0, wi / self.omega_c))
        return kp, kp * wi


def disk_forces(F: float, F_p: float) -> tuple[float, float]:
    """Contact forces of the upper and lower no-back disks (Fig. 6): two preloaded springs share the load;
    the side the load pushes on carries F_p + |F|/2 until the other side's preload is gone (|F| = 2 F_p),
    then all of it. Tension (F > 0) loads the lower no-back, compression the upper."""
    a = abs(F)
    loaded = F_p + 0.5 * a if a < 2 * F_p else a
    other = F_p - 0.5 * a if a < 2 * F_p else 0.0
    return (other, loaded) if F > 0 else (loaded, other)


def held(rig: LumpedRig, T_m: float, F: float, N_u: float, N_l: float) -> bool:
    """Karnopp stick (section 3.3, Fig. 7 (a)): a screw at rest stays held while neither way of turning it has
    the torque to overcome what holds it that way: the disk of the ratchet that blocks that direction (normal
    force N_u upward, N_l downward, with their pawls' engagement), the other ratchet's pawl (T_rw) and the ball
    screw-nut. Each direction is judged with its own power flow: the motor's torque reaches the screw as
    eta i T_m when it would drive the motion, as i T_m / eta when the motion would back-drive it."""
    T_F = F * rig.l_s / TWO_PI                   # the load's torque on the screw (tension resists upward rotation)
    T_gm = T_m * rig.i
    extra = rig.T_rw + rig.f_c * abs(F) * rig.R_e / math.sin(math.radians(rig.beta_deg))
    up = (rig.eta * T_gm if T_gm > 0 else T_gm / rig.eta) - T_F       # net torque if it turned upward
    down = (rig.eta * T_gm if T_gm < 0 else T_gm / rig.eta) - T_F     # ... if it turned downward
    return up <= rig.mu_c * N_u + extra and down >= -(rig.mu_c * N_l + extra)


def simulate_lumped(rig: LumpedRig, t_cmd: np.ndarray, v_cmd: np.ndarray, t_load: np.ndarray, f_load: np.ndarray,
                    duration: float, dt_out: float = 1e-3) -> dict[str, np.ndarray]:
    """Trim speed (mm/s, up positive) and motor current (A, positive driving the trim down) at dt_out."""
    kp, ki = rig.pi_gains()
    r = rig.l_s / TWO_PI                     # m of nut travel per rad of screw
    c = math.radians(rig.clearance_deg)
    # axial compliance between the THS and the airframe: eq. (7) without backlash (disk springs and no-back
    # stiffness in parallel) in series with the two ball contacts of eq. (1), each seen axially through
    # eq. (3)'s projection cos(alpha) sin(beta) (alpha, the helix angle, from the lead and R_e)
    alpha = math.atan(rig.l_s / (TWO_PI * rig.R_e))
    k_ball = 0.5 * rig.k_sn * (math.cos(alpha) * math.sin(math.radians(rig.beta_deg))) ** 2
    k_lp = 1.0 / (1.0 / (2 * rig.k_ds + rig.k_p) + 1.0 / k_ball)
    screw_friction_arm = rig.R_e / math.sin(math.radians(rig.beta_deg))   # m: T_f = f_c |F| R_e / sin(beta)

    def load(t):
        return float(np.interp(t, t_load, f_load))

    def dload(t, h=1e-3):
        return (load(t + h) - load(t - h)) / (2 * h)

    def rhs(t, y):
        w_m, integ, v_ref, g_u, g_l = y
        w_s = w_m / rig.i
        F = load(t)
        # command: rate-limited toward the recorded command (a first-order follower inside the limit)
        vc = float(np.interp(t, t_cmd, v_cmd)) * 1e-3
        dv_ref = max(-rig.a_cmd, min(rig.a_cmd, (vc - v_ref) / 0.005))
        w_ref = v_ref / r * rig.i
        err = w_ref - w_m
        T_cmd = kp * err + ki * integ
        T_m = max(-rig.k_t * rig.I_max, min(rig.k_t * rig.I_max, T_cmd))
        d_integ = err if T_m == T_cmd or (T_cmd > T_m) != (err > 0) else 0.0   # anti-windup (clamping)
        # no-back: upper ratchet blocks upward rotation (w_s > 0), lower blocks downward; g = angle left
        # before the pawl catches (play operator, eqs. 8-9); blocked -> its disk slips (eq. 10, Coulomb)
        F_u, F_l = disk_forces(F, rig.F_p)
        s = math.tanh(w_s / rig.w_eps)
        if c > 0:
            dg_u = -w_s if (w_s > 0 and g_u > 0) or (w_s < 0 and g_u < c) else 0.0
            dg_l = w_s if (w_s < 0 and g_l > 0) or (w_s > 0 and g_l < c) else 0.0
            blk_u = 1.0 - min(max(g_u / (0.02 * c), 0.0), 1.0)
            blk_l = 1.0 - min(max(g_l / (0.02 * c), 0.0), 1.0)
        else:
            dg_u = dg_l = 0.0
            blk_u = blk_l = 1.0
        up, down = 0.5 * (1 + s), 0.5 * (1 - s)
        # the blocked ratchet's disk slips against the motion (its normal force blended by direction, the sign by
        # s: no torque at rest, where the stick band holds); the ratchet of the other direction turns with the
        # screw, its pawl clicking over the teeth (T_rw)
        T_nb = s * rig.mu_c * (F_u * blk_u * up + F_l * blk_l * down) + rig.T_rw * s
        # the load's torque on the screw: tension pulls the trim down (resists upward rotation)
        T_F = F * r
        T_sn = rig.f_c * abs(F) * screw_friction_arm * s   # ball screw-nut friction, eqs. (5)-(6)
        T_s = T_F + T_nb + T_sn                        # resisting torque at the screw
        # gear efficiency by power flow: the motor drives the screw -> /eta, the screw back-drives -> *eta
        drive = 0.5 * (1 + math.tanh(T_s * w_s / 1e-3)) if w_s != 0 else (1.0 if T_s * T_m > 0 else 0.0)
        T_ref = T_s / rig.i * (drive / rig.eta + (1 - drive) * rig.eta)
        dw_m = (T_m - T_ref - rig.n_rotors * rig.f_v * w_m) / rig.J_eq
        if abs(w_s) < rig.w_eps and held(rig, T_m, F, F_u * blk_u, F_l * blk_l):
            dw_m = -w_m / rig.tau_stick
        return [dw_m, d_integ, dv_ref, dg_u, dg_l]

    t_out = np.arange(0.0, duration, dt_out)
    y0 = [0.0, 0.0, 0.0, c, c]
    sol = solve_ivp(rhs, (0.0, float(t_out[-1])), y0, method="RK45", t_eval=t_out, max_step=5e-4, rtol=1e-6,
                    atol=[1e-4, 1e-6, 1e-9, 1e-6, 1e-6])
    if not sol.success:
        raise RuntimeError(f"lumped rig: {sol.message}")
    w_m, integ, v_ref = sol.y[0], sol.y[1], sol.y[2]
    w_ref = v_ref / r * rig.i
    T_m = np.clip(kp * (w_ref - w_m) + ki * integ, -rig.k_t * rig.I_max, rig.k_t * rig.I_max)
    F = np.interp(t_out, t_load, f_load)
    dF = np.gradient(F, t_out)
    v = (w_m / rig.i * r - dF / k_lp) * 1e3
    return {"time_s": t_out, "trim_speed_mm_s": v, "motor_current_A": -T_m / rig.k_t,
            "speed_cmd_mm_s": np.interp(t_out, t_cmd, v_cmd), "load_force_N": F}


@dataclass
class LumpedRecord:
    clearance_deg: float = 0.0
    f_c: float = 0.0
    f_v: float = 0.0
    delay_command: float = 0.002      # s
    delay_load: float = 0.001         # s
    sensor: dict = field(default_factory=lambda: {"motor_current_A": (1.04, 0.05), "trim_speed_mm_s": (0.99, -0.01)})
    white: float = 0.05
    ar1: tuple = (0.02, 0.9)


def record(case: dict, rec: LumpedRecord, rig: LumpedRig, rng: np.random.Generator, path: Path) -> Path:
    """Run ``case`` (command and load as 'points' profiles) on the lumped rig and write a measured CSV."""
    for k in ("command", "load"):
        if case[k].get("shape") != "points":
            raise ValueError(f"lumped rig: {k} must be a 'points' profile")
    tc, vc = np.array(case["command"]["points"], dtype=float).T
    tl, fl = np.array(case["load"]["points"], dtype=float).T
    T = float(case["duration_s"])
    rig = LumpedRig(**{**rig.__dict__, "clearance_deg": rec.clearance_deg, "f_c": rec.f_c, "f_v": rec.f_v})
    # the realised inputs lag the recorded ones: the rig runs on the records shifted later by the delays
    out = simulate_lumped(rig, tc + rec.delay_command, vc, tl + rec.delay_load, fl, T)
    t = out["time_s"]
    cols = {"time_s": t, "speed_cmd_mm_s": np.interp(t, tc, vc),
            "load_force_N": np.interp(t, tl, fl) + rng.normal(0.0, 20.0, t.size)}
    for ch in ("trim_speed_mm_s", "motor_current_A"):
        g, o = rec.sensor[ch]
        s, phi = rec.ar1
        col = lfilter([1.0], [1.0, -phi], rng.normal(0.0, s * math.sqrt(1 - phi ** 2), t.size))
        cols[ch] = g * out[ch] + o + rng.normal(0.0, rec.white, t.size) + col
    with open(path, "w") as fh:
        fh.write("# source: tests/rig/lumped.py (an independently written lumped rig)\n")
        fh.write(",".join(cols) + "\n")
        for row in np.column_stack(list(cols.values())):
            fh.write(",".join(f"{x:.7g}" for x in row) + "\n")
    return Path(path)


# What the lumped rig can hide, in the diagnosis' names and units (model/effects.py): the name of the
# rig's field and the drawn range (the same ranges as tests/rig/drawn.py's HIDDEN_RANGES).
LUMPED_HIDDEN = {
    "noback_rotary_backlash": ("clearance_deg", "clearance_deg", (2.5, 9.0)),
    "screw_nut_friction": ("f_c", "f_c", (0.006, 0.02)),
    "motor_viscous_friction": ("f_v_Nms_rad", "f_v", (9e-4, 2.0e-3)),
}


def draw_lumped(rng: np.random.Generator, hidden: str | None) -> tuple[LumpedRig, LumpedRecord, tuple | None]:
    """A lumped rig with its own calibration quantities drawn (efficiency, loop tuning, viscous loss below the
    hidden range, delays, sensor gains and offsets, noise colour) and one effect hidden at a drawn value.
    Returns (rig, record settings, (effect, {name: value}) or None)."""
    rig = LumpedRig(eta=0.66 * rng.uniform(0.85, 1.15), omega_c=120.0 * rng.uniform(0.75, 1.3),
                    pm_deg=rng.uniform(50.0, 70.0), w_eps=0.02 * math.exp(rng.uniform(math.log(0.5), math.log(2.0))))
    rec = LumpedRecord(f_v=rng.uniform(0.0, 3.0e-4), delay_command=rng.uniform(0.0, 0.005),
                       delay_load=rng.uniform(0.0, 0.005),
                       sensor={"motor_current_A": (rng.uniform(0.9, 1.1), rng.uniform(-0.15, 0.15)),
                               "trim_speed_mm_s": (rng.uniform(0.9, 1.1), rng.uniform(-0.05, 0.05))},
                       ar1=(rng.uniform(0.01, 0.03), rng.uniform(0.8, 0.95)))
    h = None
    if hidden is not None:
        name, attr, (lo, hi) = LUMPED_HIDDEN[hidden]
        value = float(f"{rng.uniform(lo, hi):.4g}")
        setattr(rec, attr, value)
        h = (hidden, {name: value})
    return rig, rec, h
