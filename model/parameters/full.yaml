# THSA model configuration `full`: the paper's model (sections 2-3, Table 2).
# Every value carries its unit (as written here; converted to SI once at load time) and its source:
# "Table 2", a paper section, or "assumed" with a one-line reason. Values marked "calibrated" were
# chosen to reproduce Tables 3-4; tools/calibrate.py shows how.
name: full
description: Paper model with every nonlinear effect of sections 3.2-3.3 switched on.
effects:
  load_path_backlash: true        # eq. (7) with backlash b_pb (else ideal stiffness)
  noback_rotary_backlash: true    # eq. (8)-(9) pawl circumferential clearance
  noback_stribeck: true           # eq. (10) Stribeck (else Coulomb mu_c)
  gear_backlash: false            # the paper gives no gear backlash (Table 2); an option for diagnosis
  screw_nut_friction: true        # eq. (5) Coulomb friction of the ball screw-nut
  motor_viscous_friction: true    # motor viscous friction f_v
parameters:
  motor:
    J_m:   {value: 1.8e-4, unit: kg*m^2, source: Table 2}
    k_t:   {value: 0.38, unit: N*m/A, source: Table 2}
    R_s:   {value: 1.23, unit: ohm, source: Table 2}
    L_s:   {value: 2.25, unit: mH, source: Table 2}
    f_v:   {value: 3.0e-4, unit: N*m*s/rad, source: Table 2}
    I_max: {value: 15.0, unit: A, source: Table 2}
    U_dc:  {value: 270.0, unit: V, source: Table 2}
    T_n:   {value: 2.0, unit: N*m, source: Table 2}
    k_e:   {value: 0.38, unit: V*s/rad, source: "assumed: equivalent DC (q-axis) model of the PMSM, SI so k_e = k_t"}
    n_rotors: {value: 2, unit: "-", source: "Section 2: primary (active) and backup (passive) MBA summed on one shaft; the passive rotor adds inertia and viscous loss"}
  brake:
    T_POB:    {value: 2.5, unit: N*m, source: Table 2}
    k_stick:  {value: 500.0, unit: N*m/rad, source: "assumed: elasto-plastic presliding stiffness of the POB friction on the motor shaft (10 mrad of motor, 0.15 mrad of screw, at the 5 N*m of both brakes)"}
    t_engage: {value: 0.02, unit: s, source: "assumed: spring-applied power-off brake response time"}
    t_engage_backup: {value: 0.02, unit: s, source: "assumed: same brake type on the backup MBA"}
    t_engage_tol: {value: 0.2, unit: ms, source: "assumed: +/- spread of each POB's engagement time about its nominal (armature air gap and spring force tolerances of a spring-applied brake, coil discharge through its diode); the worst-case skew adds both brakes' spreads"}
  gearbox:
    i:        {value: 65.61, unit: "-", source: Table 2}
    k_g:      {value: 500.0, unit: N*m/deg, source: "Table 2 (mesh stiffness, gearbox output side)"}
    d_g:      {value: 50.0, unit: N*m*s/rad, source: Table 2}
    eta:      {value: 0.625, unit: "-", source: "assumed, calibrated: gear efficiency; with it the mean currents of Tables 3-4 are reproduced (independent implementations needed ~0.7)", calibrated: {against: "Tables 3-4 full-model rows, mean currents I_mo and I_ma", method: "one-at-a-time sweep (tools/calibrate.py eta); cross-fit: 0.589 on 5.1 alone, 0.658 on 5.2 alone (tools/calibrate.py --cross)"}, uncertainty: {plus_minus: 0.035, basis: "half the spread of the two single-table fits"}}
    T_tl:     {value: 192.0, unit: N*m, source: "assumed, design decision (THSA-SAF-004, issue 11): torque limiter slip torque at the gearbox output, set at acceptance on a torque bench to +/-3 % (186.2-197.8 N*m; in the tolerance campaign). Low end: above the largest normal-operation demand, the no-back breakaway at the 29 kN reversal of 5.2 with every accepted unit (breakaway screened to nominal +5 %, noback.mu_s) and screw.f_c at +20 %: 179.7 N*m at the screen, 182.7 N*m at the screen plus 3 sigma of its measurement (dt 5e-5 s), so 3.5 N*m to spare; the old 185 N*m had none (a setting 1.6 % low fired the jam monitor). High end: below the motor current-limited output eta*i*k_t*I_max (234 N*m), so a jam slips it; the thrust it lets through deflects the primary path at most 2.72 mm with the load-path tolerances at their soft corner (k_p -15 %, b_pb 0.85 mm), under the 2.9 mm LVDT threshold and the 3.2 mm tie-bar clearance (load_path.b_tb)"}
    backlash: {value: 0.5, unit: deg, source: "assumed: total mesh backlash at the output when gear_backlash is switched on"}
    backlash_wear_limit: {value: 1.0, unit: deg, source: "assumed: wear limit of the gear train's output backlash, twice the 0.5 deg of a new one (gearbox.backlash); a unit beyond it is overhauled. Not a kernel parameter: the braked free-play analysis of THSA-SAF-013 (analysis-braked-free-play-worn) runs the limit-load reversal at it, on the worse flank, so the item's 0.05 mm braked allocation is checked against this figure rather than quoted from the rationale"}
  noback:
    F_p:      {value: 500.0, unit: N, source: Table 2}
    J_rw:     {value: 3.0e-3, unit: kg*m^2, source: Table 2}
    T_rw:     {value: 0.5, unit: N*m, source: Table 2}
    k_p:      {value: 1.0e4, unit: N*m/deg, source: Table 2}
    d_p:      {value: 850.0, unit: N*m*s/rad, source: Table 2}
    omega_st: {value: 15.0, unit: r/min, source: Table 2}
    mu_s:     {value: 7.0e-3, unit: m, source: "Table 2 (friction coefficient times effective disk radius); design decision (THSA-SAF-004, issue 11): lining +/-10 % (3 sigma) after run-in, and every no-back's breakaway torque measured at acceptance (measurement sigma 0.5 %) and accepted only up to nominal +5 % (about 7 % of units are run in again or re-disked), so that with the screw-nut friction at +20 % the breakaway at the 29 kN reversal of 5.2 (179.7 N*m at +5 %, 182.7 N*m at +6.5 %) stays under the torque limiter's low end (gearbox.T_tl 192 N*m -3 % = 186.2 N*m)"}
    mu_c:     {value: 4.5e-3, unit: m, source: "Table 2 (friction coefficient times effective disk radius)"}
    clearance: {value: 6.1, unit: deg, source: "assumed, calibrated: pawl circumferential clearance (screw angle). 6.1 deg = 0.20 mm of nut travel, the travel implied by both engagement delays of the paper (0.116 s at 30 mm/s^2 in Table 3, 0.404 s at 2.5 mm/s^2 in Table 4); with the speed loop's lag here it delays t_fb,l by 0.32 s in 5.2 and gives t_fb,l = 1.127 s in 5.1 (tools/calibrate.py clearance). The text's '40 ms' is read as a typo for Table 4's 0.4 s", calibrated: {against: "Table 4 t_fb,l shift between its rows (0.404 s) and Table 3 t_fb,l", method: "one-at-a-time sweep (tools/calibrate.py clearance)"}, uncertainty: {plus_minus: 1.0, unit: deg, basis: "the sweep's t_fb,l moves 0.05 s per deg, the tables give clocks to 0.01 s"}}
    T_block:  {value: 0.6, unit: N*m, source: "assumed: pawl strain-gauge threshold above which a ratchet counts as blocked; above the freewheel friction T_rw, which alone can keep a pawl lightly loaded"}
    k_stick:  {value: 2.0e5, unit: N*m/rad, source: "assumed: elasto-plastic presliding stiffness of the friction disks (holds exactly; 0.65 mrad at 130 N*m)"}
  screw:
    l_s:   {value: 12.0, unit: mm, source: Table 2}
    R_e:   {value: 55.0, unit: mm, source: Table 2}
    f_c:   {value: 7.0e-3, unit: "-", source: Table 2}
    beta:  {value: 45.0, unit: deg, source: Table 2}
    m_b:   {value: 1.5, unit: kg, source: Table 2}
    J_s:   {value: 0.1, unit: kg*m^2, source: Table 2}
    k_sn:  {value: 5.0e8, unit: N/m, source: Table 2}
    d_sn:  {value: 1.0e6, unit: N*s/m, source: Table 2}
    b_sn:  {value: 0.0, unit: mm, source: "assumed: preloaded ball nut, no internal backlash (eq. 1 b_bs = b_nb = 0)"}
    v_slide: {value: 1.0, unit: mm/s, source: "assumed: sliding-speed band of the regularised Coulomb friction of the rolling ball contacts (0.17 r/min of the screw; ball screws do not stick)"}
  load_path:
    k_ds:  {value: 1.5e6, unit: N/m, source: Table 2}
    d_pb:  {value: 1.0e6, unit: N*s/m, source: Table 2}
    d_ds:  {value: 4.0e4, unit: N*s/m, source: "assumed, calibrated: damping of each preload disk-spring stack (interleaf friction; zeta ~0.9 for the THS mass on one stack), without which the THS rings undamped on the stacks; eq. 7 gives none. Design decision (THSA-PER-003, derived from PER-001): specified at >= 3.0e4 per stack, checked at acceptance by the sinusoidal load test (case load-path-damping-test)", calibrated: {against: "Table 3 full-model row, E_vmax 31.8 %", method: "one-at-a-time sweep (tools/calibrate.py d_ds)"}, uncertainty: {range: [2.0e4, 8.0e4], unit: N*s/m, basis: "a stand-in (interleaf friction of the disk-spring stack) eq. 7 does not have: PER-001 on 5.1 gives E_vmax 70.5 % at 0, 43.6 % at 2e4, 35.1 % at 4e4, so the verdict rests on it; carried as a tolerance in the campaign"}}
    k_p_u: {value: 5.3e7, unit: N/m, source: Table 2}
    k_p_l: {value: 6.7e7, unit: N/m, source: Table 2}
    b_pb:  {value: 0.75, unit: mm, source: Table 2}
    b_rn:  {value: 2.5, unit: mm, source: Table 2}
    b_tb:  {value: 3.2, unit: mm, source: "design decision (THSA-SAF-004/-011, issue 11), Table 2 gives 2.5 mm: tie-bar clearance of the secondary path. It must exceed the primary path's deflection under the largest jam thrust the torque limiter lets through with margin for the LVDT threshold between them. At Table 2's 2.5 mm it did not even at the old 185 N*m: with k_p_u/k_p_l -15 % and b_pb 0.85 mm (inside the campaign's tolerances) a jam deflects the path 2.61 mm, the tie bar carries jam thrust, and at a 5 mm/s trim the LVDT stays above its 2.3 mm threshold 88 ms before the jam monitor decides, so the load-path monitor declares the jam (against THSA-SAF-011). 3.2 mm: 2.72 mm worst jam deflection at the limiter's high end (197.8 N*m), 2.9 mm threshold, 0.3 mm to the clearance for its drawing tolerance and the LVDT's accuracy; a primary failure under 29 kN is still detected in 0.057 s (THSA-SAF-002)"}
    m_st:  {value: 15.0, unit: kg, source: Table 2}
    m_ug:  {value: 30.0, unit: kg, source: Table 2}
    k_att: {value: 5.0e8, unit: N/m, source: "assumed: upper gimbal to airframe attachment, stiff (the paper lumps load-path compliance into eq. 7)"}
    d_att: {value: 1.0e5, unit: N*s/m, source: "assumed: structural damping of the attachment (zeta ~0.4)"}
    k_sec: {value: 1.0e8, unit: N/m, source: "assumed: secondary path stiffness (tie bar, secondary gimbal, ACME nut) once its clearance is closed"}
    d_sec: {value: 2.0e5, unit: N*s/m, source: "assumed: contact damping of the secondary path"}
  ths:
    m_hs:   {value: 350.0, unit: kg, source: Table 2}
    k_stop: {value: 1.0e9, unit: N/m, source: "assumed: external jam stop stiffness (surface locked)"}
    d_stop: {value: 6.0e5, unit: N*s/m, source: "assumed: external jam stop damping (zeta ~0.5)"}
  control:
    omega_i:   {value: 3000.0, unit: rad/s, source: "assumed: current-loop bandwidth of the MCE (PI by pole cancellation: Kp = L_s*omega_i, Ki = R_s*omega_i)"}
    omega_c:   {value: 115.0, unit: rad/s, source: "assumed, calibrated: speed-loop crossover; PI gains designed from it with python-control (model/control_design.py)", calibrated: {against: "Table 4 E_vmax of both rows and their t_fb,l", method: "one-at-a-time sweep (tools/calibrate.py omega_c)"}, uncertainty: {plus_minus: 25.0, unit: rad/s, basis: "loop tuning the paper does not give; the sweep's E_vmax moves < 1 % across 90-150 rad/s"}}
    pm_target: {value: 60.0, unit: deg, source: "assumed: speed-loop design phase margin"}
    speed_gain_scale: {value: 1.0, unit: "-", source: "assumed: the speed PI gains the EMCU runs, as a multiple of the designed ones (1 = as designed; a gain scaling error of the software is a change of it)"}
    speed_integral_scale: {value: 1.0, unit: "-", source: "assumed: the speed PI integral gain the EMCU runs, as a multiple of the designed one after speed_gain_scale (1 = as designed; 0 = the integrator lost, e.g. clamped by a wrong anti-windup limit: the mutant speed-integral-lost)"}
    a_cmd:     {value: 26.0, unit: mm/s^2, source: "assumed, calibrated: EMCU trim-acceleration limit on the speed command (nut side); reproduces the Table 3 row without load-path compliance (14.8 %), whose error the text leaves unexplained, and leaves 5.2's 2.5 mm/s^2 ramps untouched", calibrated: {against: "Table 3 row without load-path compliance, E_vmax 14.8 %", method: "one-at-a-time sweep (tools/calibrate.py a_cmd)"}, uncertainty: {plus_minus: 2.0, unit: mm/s^2, basis: "a stand-in with no physical basis in the paper (the EMCU's command shaping is not given): the sweep moves that E_vmax by ~1.7 % per mm/s^2; the quadrant cases now command within it"}}
    tau_cmd:   {value: 0.0, unit: s, source: "assumed: optional first-order filter on the speed command (off)"}
    dt_ctrl:   {value: 1.0e-4, unit: s, source: "assumed: EMCU / MCE sampling period (10 kHz)"}
    ccdl_period: {value: 0.5, unit: ms, source: "assumed: frame period of the cross-channel data link between the two EMCU channels (2 kHz); the channel that detects a fault drops its POB at once, the other drops its POB when the detection reaches it at the next CCDL frame (section 2: each MBA has its own channel and POB)"}
  monitor:
    jam_speed_threshold: {value: 10.0, unit: r/min, source: "assumed: |RVDT speed - motor speed / i| threshold, screw side; 3.6 x the largest nominal discrepancy (2.8 r/min at the 5.2 reversal, metric max_speed_discrepancy_rpm)"}
    jam_time_threshold:  {value: 0.02, unit: s, source: "assumed: persistence time of the jam monitor; short, because in a jam the thrust the torque limiter lets through deflects the primary path towards the tie-bar clearance within ~0.05 s of the limiter slipping"}
    jam_angle_threshold: {value: 2.0, unit: deg, source: "assumed: position discrepancy (motor angle / i - RVDT angle, screw side) that also declares a jam; catches the slow sustained limiter slip of small internal jams that never reach the speed threshold (found by analysis-internal-jam-boundary); the mesh deflection at the limiter setting is 0.37 deg, the optional gear backlash 0.5 deg"}
    lvdt_threshold:      {value: 2.9, unit: mm, source: "assumed, design decision (issue 11): secondary-path clearance variation threshold, between the primary path's largest deflection under a jam thrust (2.30 mm nominal at the 192 N*m setting, 2.72 mm at the limiter's +3 % with the load-path tolerances at their soft corner, so a jam is never seen by the load-path monitor) and the tie-bar clearance b_tb = 3.2 mm that a primary failure closes (3.86 mm peak in paper-5.3-load-path-failure)"}
    lvdt_time_threshold: {value: 0.05, unit: s, source: "assumed: persistence time of the load path monitor; long enough that a jam is attributed to the jam monitor first"}
    speed_filter_tau:    {value: 0.005, unit: s, source: "assumed: first-order filter on the RVDT and motor speed signals used by the jam monitor"}
solver:
  dt:     {value: 2.0e-5, unit: s, source: "fixed step; resolves the ball and pawl contact transients (see tools/bench_sim.py for step convergence)"}
  log_dt: {value: 1.0e-3, unit: s, source: "output sampling period of the time series"}
# Calibration of `verify diagnose`: the continuous quantities in which every test rig differs from this
# model (efficiency, loop tuning, damping, delays, sensor scaling). The diagnosis fits them first, within
# these physical bounds, and fits every structural effect jointly with them. Units as written; `reason`
# says why the bounds are what they are. `parameters` keys act on the model, `replay` on the replayed
# inputs, `sensor` on the measured outputs (linear, solved in closed form within the bounds).
calibration:
  parameters:
    gearbox.eta:      {lo: 0.50, hi: 0.85, unit: "-", reason: "gear efficiency: the file value is itself calibrated (independent implementations needed ~0.7); spur/planetary stages of a THSA lie within 0.5-0.85"}
    motor.f_v:        {lo: 0.0, hi: 5.0e-4, unit: N*m*s/rad, reason: "viscous losses reflected to the motor shaft (bearings, seals, screw lubrication): Table 2's 3e-4 with its uncertainty; the model has no separate screw viscous term, so the screw's viscous loss is lumped here (its current signature is the same, proportional to speed)"}
    control.omega_c:  {lo: 70.0, hi: 170.0, unit: rad/s, reason: "speed-loop crossover (the PI gain): assumed 115 rad/s, a real MCE's tuning within -40/+50 %"}
    control.pm_target: {lo: 40.0, hi: 80.0, unit: deg, reason: "speed-loop design phase margin, which sets the PI's integral time at a given crossover"}
    load_path.d_ds:   {lo: 8.0e3, hi: 2.0e5, unit: N*s/m, reason: "disk-spring stack damping (interleaf friction): assumed 4e4, known to a factor 5 either way"}
    gearbox.d_g:      {lo: 25.0, hi: 100.0, unit: N*m*s/rad, reason: "gear-mesh damping (lubricant film, bearing losses): Table 2's 50, a value of the paper's rig, not assumed as the disk damping is, so known to a factor 2 either way (a scope decision, issue 10: with x0.2-5 drawn, 2 of the first 5 drawn-rig records missed, a 2.03 deg gear backlash on a rig at x2.8 absorbed by the crossover, the current gain and this damping all at their bounds, and a 0.37 mm load-path backlash at x0.21; the diagnosis is measured within x0.5-2). It sets how the screw rings on the mesh stiffness when a pawl catches after its clearance: a rig whose train is better damped or stiffer (tests/rig/lumped.py is rigid) shows no such ring, and a model that keeps it charges the clearance with the ring's misfit"}
  replay:
    delay_command:    {lo: 0.0, hi: 0.008, unit: s, reason: "time by which the rig's realised speed command lags the recorded one (acquisition and EMCU latency, up to 8 ms)"}
    delay_load:       {lo: 0.0, hi: 0.008, unit: s, reason: "time by which the applied load lags the recorded load-cell signal (load-cell filter, up to 8 ms)"}
  sensor:
    current_gain:     {lo: 0.85, hi: 1.15, unit: "-", reason: "current-sensor scale: +-15 % covers shunt and Hall sensor tolerances"}
    current_offset:   {lo: -0.5, hi: 0.5, unit: A, reason: "current-sensor offset: 0.5 A is 3 % of I_max"}
    current_drift:    {lo: -0.3, hi: 0.3, unit: A, reason: "slow drift of the current sensor over the record (thermal): each of a linear and a quadratic term in time, over the record"}
    speed_gain:       {lo: 0.85, hi: 1.15, unit: "-", reason: "trim-speed sensor scale (LVDT/encoder differentiation and scaling)"}
    speed_offset:     {lo: -0.3, hi: 0.3, unit: mm/s, reason: "trim-speed sensor offset"}
    speed_drift:      {lo: -0.3, hi: 0.3, unit: mm/s, reason: "slow drift of the trim-speed sensor over the record: linear and quadratic term"}
  model_form:
    screw.v_slide:    {factor: 2.0, unit: mm/s, reason: "sliding-speed band of the regularised ball-contact Coulomb friction: a numerical choice (assumed 1 mm/s), no measurement fixes it; a factor 2 either way keeps it well below the trim speeds and above the solver's resolution"}
    noback.k_stick:   {factor: 2.0, unit: N*m/rad, reason: "presliding stiffness of the no-back friction disks: a numerical choice (assumed 2e5 N*m/rad, 0.65 mrad at 130 N*m); a factor 2 either way keeps the presliding angle sub-milliradian"}
    brake.k_stick:    {factor: 2.0, unit: N*m/rad, reason: "presliding stiffness of the POB friction on the motor shaft: a numerical choice (assumed 500 N*m/rad, 10 mrad of motor at 5 N*m); a factor 2 either way"}
