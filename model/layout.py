"""The compiled kernel's data, declared once: parameter record, state, channels, run-wide figures.

Every layout the kernel (model/drivetrain.py) reads or writes is a numpy structured dtype generated
from the declarations below, so a quantity keeps one name from the parameter file to the channel:

- ``PARAMETER_DTYPE``: one nested record per parameter group, one field per parameter key of the
  YAML (``noback.k_stick`` is ``p.noback.k_stick`` in the kernel), in SI, disabled effects at their
  "off" value (model/params.py ``Config.effective``); the effects' parameters come from their
  declaration in model/effects.py; plus ``derived`` (computed once before the run,
  each with its formula) and ``run`` (step, logging and operating mode of this run).
- ``STATE_DTYPE``: the initial state (``model.simulator.initial_state``), one field per state variable.
- ``CHANNEL_DTYPE``: one logged row; field names are the public channel names of
  :class:`model.result.SimResult` (units in the name).
- ``SUMMARY_DTYPE``: run-wide figures at the full step rate (peaks, detection, brake times).

No index constants: the kernel reads ``p.screw.k_sn``, writes ``row.motor_current_A``.
"""
from __future__ import annotations

import numpy as np

from thsa_verify.model.effects import REGISTRY as EFFECT_REGISTRY

# ------------------------------------------------------------------ parameters
# YAML keys the kernel reads, by group (Table 2 symbols, plus assumed ones; see the parameter files),
# apart from the effects' parameters, which model/effects.py declares and which are added below.
_BASE_PARAMETERS: dict[str, tuple[str, ...]] = {
    "motor": ("J_m", "n_rotors", "k_t", "k_e", "R_s", "L_s", "U_dc", "I_max"),
    "brake": ("T_POB", "k_stick", "t_engage", "t_engage_backup"),
    "gearbox": ("i", "k_g", "d_g", "eta", "T_tl"),
    "noback": ("F_p", "J_rw", "T_rw", "k_p", "d_p", "mu_c", "T_block", "k_stick"),
    "screw": ("l_s", "R_e", "beta", "m_b", "J_s", "k_sn", "d_sn", "b_sn", "v_slide"),
    "load_path": ("k_ds", "d_ds", "d_pb", "k_p_u", "k_p_l", "b_rn", "b_tb", "m_st", "m_ug", "k_att", "d_att",
                  "k_sec", "d_sec"),
    "ths": ("m_hs", "k_stop", "d_stop"),
    "control": ("omega_i", "tau_cmd", "a_cmd", "dt_ctrl", "ccdl_period"),
    "monitor": ("jam_speed_threshold", "jam_time_threshold", "jam_angle_threshold", "lvdt_threshold",
                "lvdt_time_threshold", "speed_filter_tau"),
}


def _with_effect_parameters(base: dict[str, tuple[str, ...]]) -> dict[str, tuple[str, ...]]:
    out = {group: list(syms) for group, syms in base.items()}
    for e in EFFECT_REGISTRY:
        for p in e.parameters:
            group, sym = p.key.split(".")
            if sym not in out.setdefault(group, []):
                out[group].append(sym)
    return {group: tuple(syms) for group, syms in out.items()}


PARAMETERS: dict[str, tuple[str, ...]] = _with_effect_parameters(_BASE_PARAMETERS)

# Quantities derived once before the run (model.simulator.derived_values computes them), with their meaning.
DERIVED: dict[str, str] = {
    "J_M": "motor shaft inertia, both rotors: n_rotors * J_m (section 2)",
    "fv_total": "viscous loss of both rotors: n_rotors * f_v",
    "sin_alpha": "sine of the helix lead angle alpha = atan(l_s / (2 pi R_e)) (eq. 3)",
    "cos_alpha": "cosine of the helix lead angle",
    "a_th": "screw rotation -> ball normal displacement R_e sin(alpha) sin(beta) (eq. 3)",
    "a_x": "axial motion -> ball normal displacement cos(alpha) sin(beta) (eq. 3)",
    "l2pi": "screw lead per radian l_s / (2 pi)",
    "w_per_v": "motor rad/s per nut m/s: i / l2pi",
    "half_backlash_g": "half of the gear mesh backlash",
    "c_disk": "bristle damping of the no-back disks, critical on the ratchet wheel: 2 sqrt(k_stick J_rw)",
    "c_br": "bristle damping of the POBs, critical on the motor shaft: 2 sqrt(k_stick J_M)",
    "Kp_i": "current-loop PI by pole cancellation: L_s omega_i",
    "Ki_i": "current-loop PI by pole cancellation: R_s omega_i",
    "Kp_w": "speed-loop PI gain (model/control_design.py)",
    "Ki_w": "speed-loop PI integral gain (model/control_design.py)",
    "ctrl_every": "kernel steps per EMCU sample: dt_ctrl / dt",
    "a_cmd_filter": "command filter gain per EMCU sample: 1 - exp(-dt_ctrl / tau_cmd) (0 without the filter)",
    "a_speed_filter": "monitors' speed filter gain per EMCU sample: dt_ctrl / (speed_filter_tau + dt_ctrl)",
}

# This run: step, logging, operating mode.
RUN: dict[str, str] = {
    "dt": "fixed step (s)",
    "log_every": "steps per logged row",
    "drive_on": "1: the inverter drives the motor; 0: unpowered",
    "brakes_initial": "1: both POBs engaged from t = 0",
    "monitors_on": "1: the jam and load-path monitors run",
}


def _group_dtype(fields) -> np.dtype:
    return np.dtype([(name, np.float64) for name in fields])


PARAMETER_DTYPE = np.dtype([(group, _group_dtype(fields)) for group, fields in PARAMETERS.items()]
                           + [("derived", _group_dtype(DERIVED)), ("run", _group_dtype(RUN))])
PARAMETER_KEYS: tuple[str, ...] = tuple(f"{g}.{s}" for g, syms in PARAMETERS.items() for s in syms)

# ------------------------------------------------------------------ state
# Generalised coordinates and internal states, SI (section 3; model/drivetrain.py describes each body).
STATE: dict[str, str] = {
    "th_m": "motor angle (rad)", "w_m": "motor speed (rad/s)",
    "phi": "torque-limiter slip angle (rad)",
    "th_s": "screw angle (rad)", "w_s": "screw speed (rad/s)",
    "th_u": "upper ratchet wheel angle (rad)", "w_u": "upper ratchet wheel speed (rad/s)",
    "th_l": "lower ratchet wheel angle (rad)", "w_l": "lower ratchet wheel speed (rad/s)",
    "ref_u": "upper pawl tooth reference (rad)", "ref_l": "lower pawl tooth reference (rad)",
    "x_s": "screw axial position (m)", "v_s": "screw axial speed (m/s)",
    "x_g": "upper gimbal position (m)", "v_g": "upper gimbal speed (m/s)",
    "x_n": "nut / THS position (m)", "v_n": "nut / THS speed (m/s)",
    "d_b": "ball normal displacement (m)", "v_b": "ball normal speed (m/s)",
    "cur": "motor current (A)",
    "F_du": "upper no-back disk bristle torque (N*m)", "F_dl": "lower no-back disk bristle torque (N*m)",
    "F_ru": "upper freewheel bristle torque (N*m)", "F_rl": "lower freewheel bristle torque (N*m)",
    "F_br": "POB bristle torque (N*m)",
}
STATE_DTYPE = _group_dtype(STATE)

# Sampled controller (EMCU speed and current loops, monitors, brake commands): written at each EMCU
# tick (every ``derived.ctrl_every`` steps), read by the mechanics in between.
CONTROLLER: dict[str, tuple[type, str]] = {
    "v_cmd": (np.float64, "speed command sampled at this tick (m/s)"),
    "F_L": (np.float64, "load force sampled at this tick (N)"),
    "v_r": (np.float64, "acceleration-limited command (m/s)"),
    "v_f": (np.float64, "filtered command (m/s)"),
    "i_ref": (np.float64, "current reference (A)"),
    "w_int": (np.float64, "speed-loop integrator (A)"),
    "u": (np.float64, "inverter voltage (V)"),
    "i_int": (np.float64, "current-loop integrator (V)"),
    "wf_rvdt": (np.float64, "filtered RVDT speed, screw side (rad/s)"),
    "wf_mot": (np.float64, "filtered motor speed / i (rad/s)"),
    "jam_timer": (np.float64, "time the speed discrepancy has exceeded its threshold (s)"),
    "lp_timer": (np.float64, "time the LVDT variation has exceeded its threshold (s)"),
    "detected": (np.bool_, "a monitor has declared a failure"),
    "frozen": (np.bool_, "the drive is frozen (inverter off)"),
    "t_cmd_brake": (np.float64, "time the brakes were commanded (s), -1 if not"),
    "t_cmd_brake2": (np.float64, "time the backup channel commands its POB: the next CCDL frame after the detection (s), -1 if not"),
    "b1": (np.bool_, "primary POB engaged"),
    "b2": (np.bool_, "backup POB engaged"),
}
CONTROLLER_DTYPE = np.dtype([(name, typ) for name, (typ, _doc) in CONTROLLER.items()])

# Effects of the injected faults on the mechanics (section 3.4), set when a fault activates.
FAULT_EFFECTS: dict[str, tuple[type, str]] = {
    "jam_ext": (np.bool_, "an external jam stop is active"),
    "x_lock": (np.float64, "nut position of the jam stop (m)"),
    "wall": (np.float64, "0: the stop holds both ways; +1 / -1: a wall above / below the nut"),
    "k_stop": (np.float64, "stop stiffness (N/m)"),
    "f_extra": (np.float64, "friction factor added to screw.f_c (internal jam)"),
    "F_extra": (np.float64, "load-independent screw-nut friction force (N) (internal jam)"),
    "att_gap": (np.float64, "backlash inserted between the upper gimbal and the airframe (m)"),
}
FAULT_EFFECTS_DTYPE = np.dtype([(name, typ) for name, (typ, _doc) in FAULT_EFFECTS.items()])

# What else a run carries from one step to the next (model.drivetrain.run_chunk keeps it between chunks).
MEMO: dict[str, tuple[type, str]] = {
    "st_du": (np.bool_, "upper no-back disk stuck"), "st_dl": (np.bool_, "lower no-back disk stuck"),
    "st_ru": (np.bool_, "upper ratchet freewheel stuck"), "st_rl": (np.bool_, "lower ratchet freewheel stuck"),
    "st_br": (np.bool_, "POB friction stuck"),
    "tl_stuck": (np.bool_, "torque limiter stuck (its breakout torque holds)"),
    "x_n0": (np.float64, "nut position at the start (m): nut_position_mm is measured from it"),
    "blk_u": (np.bool_, "upper ratchet seen blocked at the last logged step"),
    "blk_l": (np.bool_, "lower ratchet seen blocked at the last logged step"),
    "first_step": (np.bool_, "no step observed yet"),
}
MEMO_DTYPE = np.dtype([(name, typ) for name, (typ, _doc) in MEMO.items()])

# ------------------------------------------------------------------ logged channels
# Public channel names (units in the name; speeds positive = trim upward, load positive = tensile,
# motor current with the paper's sign: positive current drives the trim downward, as in Tables 3-4).
CHANNELS: dict[str, str] = {
    "t": "time (s)",
    "speed_cmd_mm_s": "trim speed command",
    "trim_speed_mm_s": "nut / THS speed",
    "load_force_N": "aerodynamic load F_L, tensile positive",
    "motor_current_A": "motor current, paper sign",
    "motor_speed_rpm": "motor speed",
    "rvdt_speed_rpm": "screw speed (RVDT)",
    "nut_position_mm": "nut travel from the start",
    "lvdt_secondary_mm": "tie-bar clearance variation (screw axial position)",
    "lvdt_nut_mm": "secondary-nut clearance variation",
    "ratchet_upper_blocked": "1 while the upper pawl torque exceeds noback.T_block",
    "ratchet_lower_blocked": "1 while the lower pawl torque exceeds noback.T_block",
    "noback_upper_torque_Nm": "upper no-back disk friction torque",
    "noback_lower_torque_Nm": "lower no-back disk friction torque",
    "motor_torque_Nm": "electromagnetic torque",
    "torque_limiter_slip_deg": "torque-limiter slip angle",
    "primary_path_force_N": "force of the primary load path (eq. 7) on the screw",
    "secondary_path_force_N": "force of the secondary path (tie bar, secondary nut)",
    "brake_engaged": "number of POBs engaged",
    "screw_torque_Nm": "torque the torque limiter transmits to the screw",
    "noback_axial_mm": "screw axial position relative to the upper gimbal",
    "noback_upper_normal_N": "normal force on the upper no-back disk",
    "noback_lower_normal_N": "normal force on the lower no-back disk",
    "frozen": "1 once a monitor has frozen the drive",
    "speed_discrepancy_rpm": "filtered |RVDT speed - motor speed / i| the jam monitor reads",
    "screw_axial_mm": "screw axial position",
    "speed_ref_mm_s": "shaped speed reference the speed loop follows (after the acceleration limit and filter)",
}
CHANNEL_DTYPE = _group_dtype(CHANNELS)

# ------------------------------------------------------------------ run-wide figures
SUMMARY: dict[str, str] = {
    "status": "0 ok, 1 diverged",
    "fail_time": "time of the divergence (s)",
    "fail_code": "state that diverged (model.simulator.FAIL_STATES)",
    "peak_cur": "largest |motor current| (A)",
    "peak_T_em": "largest |motor torque| (N*m)",
    "peak_T_tl": "largest |torque-limiter output| (N*m)",
    "slip_total": "accumulated torque-limiter slip (rad)",
    "peak_F_sec": "largest secondary-path force (N)",
    "peak_F_prim": "largest |primary-path force| (N)",
    "max_disc": "largest filtered speed discrepancy before a freeze (rad/s)",
    "max_lvdt": "largest LVDT clearance variation before a freeze (m)",
    "det_time": "monitor detection time (s), -1 if none",
    "monitor": "1 jam monitor, 2 load-path monitor",
    "brake1_time": "primary POB engagement time (s), -1 if none",
    "brake2_time": "backup POB engagement time (s), -1 if none",
    "x_freeze": "nut position when the brakes first hold the stopped drive (m)",
    "post_freeze_drift": "largest nut drift after that (m)",
    "n_events": "events recorded",
    "overflow": "1 if more than MAX_EVENTS events occurred",
    "frozen": "1 if the drive ended frozen with both brakes engaged",
    "steps": "steps integrated",
    "x_detect": "nut position at detection (m)",
    "peak_T_bs": "largest |torque of the ball contacts on the screw| (N*m): the thread load downstream of the limiter",
}
SUMMARY_DTYPE = _group_dtype(SUMMARY)

# ------------------------------------------------------------------ faults and events
# Fault rows: (kind, time_s, a, b, c); kinds (model.scenario.Fault):
F_EXTERNAL_JAM = 1     # a: lock position (m, NaN = where the nut is), b: stop stiffness (N/m, NaN = ths.k_stop)
F_INTERNAL_JAM = 2     # a: friction factor added to screw.f_c, b: load-independent friction force (N)
F_LOAD_PATH = 3        # a: backlash inserted between the upper gimbal and the airframe (m)
FAULT_COLUMNS = 5

# Event codes -> names (SimResult.events).
EVENTS: dict[int, str] = {1: "upper_blocked", 2: "upper_free", 3: "lower_blocked", 4: "lower_free",
                          5: "detected", 6: "brake1", 7: "brake2", 8: "fault"}
E_UPPER_BLOCKED, E_UPPER_FREE, E_LOWER_BLOCKED, E_LOWER_FREE, E_DETECTED, E_BRAKE1, E_BRAKE2, E_FAULT = EVENTS
MAX_EVENTS = 4096


def new_parameters() -> np.record:
    """A zeroed parameter record (one element of PARAMETER_DTYPE), filled by model.simulator."""
    return np.zeros(1, PARAMETER_DTYPE)[0]
