"""Names, units and meanings of every metric a requirement criterion may use.

A criterion names one of these metrics; its unit must match. Values are computed by
:mod:`verification.metrics` from one simulation result (or by an analysis, for the
speed-loop margins). ``kind`` is ``float``, ``bool``, ``int`` or ``str``.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MetricInfo:
    name: str
    unit: str
    kind: str
    description: str


def _m(name: str, unit: str, kind: str, description: str) -> MetricInfo:
    return MetricInfo(name, unit, kind, description)


METRICS: dict[str, MetricInfo] = {m.name: m for m in [
    # Paper section 5 performance indexes (Tables 3-4)
    _m("I_mo_A", "A", "float", "Mean motor phase current under opposing load (paper sign: positive drives trim downward)."),
    _m("I_ma_A", "A", "float", "Mean motor phase current under aiding load (paper sign: positive drives trim downward)."),
    _m("E_vmax_pct", "%", "float", "Maximum trim-speed tracking error, percent of the command amplitude."),
    _m("E_vmean_pct", "%", "float", "Mean trim-speed tracking error, percent of the command amplitude."),
    _m("t_bf_l_s", "s", "float", "Clock of the first lower ratchet switch from blocked to freewheeling."),
    _m("t_bf_u_s", "s", "float", "Clock of the first upper ratchet switch from blocked to freewheeling."),
    _m("t_fb_l_s", "s", "float", "Clock of the first lower ratchet switch from freewheeling to blocked."),
    _m("t_fb_u_s", "s", "float", "Clock of the first upper ratchet switch from freewheeling to blocked."),
    # Envelope and protection
    _m("peak_motor_current_A", "A", "float", "Largest magnitude of the primary motor phase current."),
    _m("current_limit_A", "A", "float", "Current limit I_max the drive was configured with."),
    _m("peak_motor_torque_Nm", "N*m", "float", "Largest magnitude of the electromagnetic motor torque."),
    _m("peak_screw_torque_Nm", "N*m", "float", "Largest magnitude of the torque transmitted by the torque limiter to the screw."),
    _m("peak_ball_torque_Nm", "N*m", "float", "Largest torque of the ball contacts on the screw (thread load of the ball screw, whose thrust the load path carries): limiter output less screw-nut friction and no-back drag, plus the screw inertia's share when the nut stops."),
    _m("brake_engage_skew_worst_s", "s", "float", "Worst-case POB engagement skew: the simulated skew plus both brakes' engagement-time spreads (brake.t_engage_tol)."),
    _m("E_shaper_max_pct", "%", "float", "Largest lag of the EMCU's shaped speed reference behind the command (acceleration limit a_cmd), percent of the command amplitude: the part of E_vmax that is the command shaping, by design."),
    _m("E_drive_max_pct", "%", "float", "Largest error of the trim speed against the shaped speed reference the speed loop follows, percent of the command amplitude: the drive's own tracking."),
    _m("torque_limiter_setting_Nm", "N*m", "float", "Slip torque of the gearbox torque limiter."),
    _m("torque_limiter_slip_deg", "deg", "float", "Total slip angle of the torque limiter over the run."),
    _m("max_hold_drift_um", "um", "float", "Largest surface (nut) displacement from its position at the start of the hold window."),
    _m("reversal_lost_motion_mm", "mm", "float", "Peak-to-peak screw rotation as nut travel (RVDT angle x l_s / 2 pi) in a run with no trim commanded: the drive train's lost motion (pawl clearance, gear backlash) as the load reverses; none when a trim is commanded."),
    _m("load_path_damping_Ns_m", "N*s/m", "float", "Equivalent viscous damping of the primary load path from a sinusoidal load test with no trim: energy dissipated per cycle over pi omega X^2 (primary-path force against the screw's axial deflection); none for any other run."),
    _m("secondary_path_peak_force_N", "N", "float", "Largest magnitude of the force carried by the secondary load path."),
    _m("secondary_path_held_force_N", "N", "float", "Smallest magnitude of the secondary load path's force while the surface is held frozen (from 0.1 s after both brakes engaged to the end of the run): the load it carries, not the impact of its clearance closing."),
    _m("primary_path_peak_force_N", "N", "float", "Largest magnitude of the force carried by the primary load path."),
    _m("max_lvdt_variation_mm", "mm", "float", "Largest secondary-path clearance variation seen by the LVDTs."),
    _m("max_speed_discrepancy_rpm", "rpm", "float", "Largest |RVDT speed - motor speed / i| seen by the jam monitor, screw side."),
    _m("brake_engage_skew_s", "s", "float", "Time between the first and second power-off brake engagement (0 when together)."),
    # Faults and monitoring (section 3.4 / 5.3)
    _m("detected", "", "bool", "A monitor detected a fault."),
    _m("detection_time_s", "s", "float", "Time from the first injected fault to detection."),
    _m("detection_travel_mm", "mm", "float", "Screw travel (nut-equivalent, from the RVDT) between the first fault and its detection."),
    _m("monitor", "", "str", "Which monitor fired first: 'jam', 'load_path' or 'none'."),
    _m("frozen", "", "bool", "Both channels in fail/frozen with both POBs engaged at the end of the run."),
    _m("post_freeze_drift_mm", "mm", "float", "Surface motion once frozen: max |x - x_freeze| after both POBs engaged and stopped the drive."),
    _m("freeze_stopping_distance_mm", "mm", "float", "Surface travel from fault detection until the POBs hold the drive stopped."),
    _m("false_alarms", "", "int", "Number of monitor detections in a run with no injected fault."),
    # Analysis: internal-jam magnitude sweep (verification/analyses.py)
    _m("internal_jam_boundary_N", "N", "float", "Smallest internal-jam friction force that the monitors detect (bisection)."),
    _m("largest_harmless_jam_N", "N", "float", "Largest internal-jam friction force that is absorbed without slip, overcurrent or tracking loss."),
    _m("undetected_harmful_jams", "", "int", "Internal-jam magnitudes in the sweep that are neither detected nor harmless."),
    # Analysis (python-control on the linearised speed loop)
    _m("phase_margin_deg", "deg", "float", "Phase margin of the linearised speed loop."),
    _m("gain_margin_db", "dB", "float", "Gain margin of the linearised speed loop."),
    _m("crossover_rad_s", "rad/s", "float", "Gain crossover frequency of the linearised speed loop."),
]}
