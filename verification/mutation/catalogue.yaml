# Design-fault mutants of the THSA (issue 11): each one is a physically meaningful change of the model's
# parameters or settings that a real design, build or software error would make. `verify mutate` runs
# every requirement's evidence (its verified_by cases) against each one: a requirement whose verdict no
# mutant turns from pass to fail has evidence that cannot fail.
#
# Each mutant changes parameters of the case's own configuration:
#   scale: {key: factor}     value x factor (the file's unit)
#   add:   {key: offset}     value + offset (the file's unit)
#   set:   {key: value}      value (the file's unit)
#   with:  [effect:name=value, ...]   switch an effect on (model/params.py EFFECTS)
# A mutant that is known to violate no requirement's intent is declared `equivalent:` with the reason and
# the figures that show it; a mutant that kills nothing without that is reported as a gap in the
# requirements.
#
# Adequacy is judged per criterion as well: each of a requirement's own criteria needs a mutant that fails
# it (its children's kills do not count for it), or a reason under `justified_criteria:` at the end of
# this file ("<requirement> <criterion>": why no design fault should fail it, with the figures), or the
# item's own `mutation_justification:`; otherwise `verify mutate` lists it as "criterion cannot fail".
mutants:
  - id: limiter-high
    title: Torque limiter set 30 % high
    change: {scale: {gearbox.T_tl: 1.3}}
    fault: >-
      The friction limiter's spring pack is shimmed to 1.3 x the setting at assembly (or the disks glaze):
      the limiter lets through 250 N*m, more than the screw, the no-back and the load path are sized for in a jam.
  - id: backup-brake-late
    title: Backup power-off brake engages 50 ms late
    change: {add: {brake.t_engage_backup: 0.05}}
    fault: >-
      The backup POB's armature air gap is out of adjustment (or its coil discharge diode is missing), so the
      spring-applied brake closes 50 ms after the primary one: for that time one brake alone holds the drive.
  - id: noback-preload-low
    title: No-back preload 50 % low
    change: {scale: {noback.F_p: 0.5}}
    fault: >-
      The no-back's disk-spring preload stack has relaxed (or a spring was left out): F_p = 250 N instead of 500 N,
      so the no-back's friction disks carry less normal force at small loads and the load path's free play grows.
    equivalent: >-
      The preload acts only while |F_L| < 2 F_p (eq. 7), 1 kN nominal, 0.5 kN here: below it the disk springs, not the
      load, press the friction disks. The evidence barely moves (verify mutate figures, adaptive solver, session 19:
      PER-001 worst E_vmax 35.051 -> 35.042 %, E_vmean 0.496 -> 0.498 % of 1 %; SAF-011 worst detection travel 4.549 ->
      4.557 mm of 5.5 mm; SAF-002 held secondary-path force 29.0 kN unchanged; hold drift 0 um at +/-40 kN; SAF-013 lost
      motion at a limit-load reversal 0.2103 -> 0.2103 mm of 0.30 mm, braked 0.0384 -> 0.0384 mm of 0.05 mm). The one
      requirement whose evidence lies below 1 kN is PER-003: its 15 Hz test loads the load path with +/-500 N, and its
      equivalent damping falls 2.9 %, 79 889 -> 77 536 N*s/m, against the 60 000 it requires, so the requirement's
      intent (damping enough for the axial mode) still holds; no other requirement states a behaviour at loads below
      1 kN, so it violates no requirement's intent.
  - id: disk-friction-low
    title: No-back friction disks 40 % less friction
    change: {scale: {noback.mu_s: 0.6, noback.mu_c: 0.6}}
    fault: >-
      Contaminated (oiled) or worn no-back friction disks: static and kinetic friction 0.6 x nominal, so the no-back
      holds a smaller share of the back-driving torque of an aiding load.
    equivalent: >-
      At 0.6 x friction the no-back still holds the limit load: hold drift 0.0 um at +40 kN and -40 kN (required <= 10 um),
      and tracking barely moves (PER-001 worst E_vmax 35.051 -> 35.050 % of 40 %; verify mutate figures, adaptive solver,
      session 19; with the fixed kernel 35.138 -> 35.176 %); the lost motion at a limit-load reversal grows from 0.210 to
      0.224 mm of the 0.30 mm of SAF-013 (the braked one stays 0.0384 mm of 0.05 mm); irreversibility is first lost between
      0.3 x (drift 0 um) and 0.2 x (83 mm), the oiled-disk mutant below, which kills THSA-SAF-003. A 40 % friction loss is
      within the design's margin, not a violation of any requirement's intent.
  - id: pawl-clearance-x3
    title: Ratchet pawl clearance 3 x nominal
    change: {scale: {noback.clearance: 3.0}}
    fault: >-
      Worn ratchet teeth or pawls: 18.3 deg of circumferential clearance, so each reversal of the no-back's blocking
      side lets the screw turn that much before the pawl takes the torque.
  - id: jam-speed-threshold-x3
    title: Jam monitor speed threshold 3 x nominal
    change: {scale: {monitor.jam_speed_threshold: 3.0}}
    fault: >-
      The jam monitor's RVDT / motor speed discrepancy threshold is configured at 30 r/min instead of 10 r/min
      (a units or scaling error in the EMCU software): a jam is seen later or only through the position criterion.
    equivalent: >-
      Every jam of the evidence is still detected by the jam monitor at the same instant (SAF-011 worst detection time
      0.2985 s of 0.4 s and travel 4.550 mm of 5.5 mm, unchanged; SAF-012 0.0047 s of 0.2 s, unchanged): its position
      criterion (2 deg of motor / RVDT angle discrepancy) fires then whatever the speed threshold, and no nominal run comes
      near either criterion (SAF-004: 0 false alarms; SAF-013 lost motion 0.2103 mm, unchanged: the drive is off there). It
      violates no requirement's intent; it shows that on these cases the
      speed criterion is not the one that detects.
  - id: lvdt-persistence-x10
    title: Load path monitor persistence 10 x nominal
    change: {scale: {monitor.lvdt_time_threshold: 10.0}}
    fault: >-
      The LVDT monitor's confirmation time is 0.5 s instead of 0.05 s (a wrong software constant): a primary load path
      failure is confirmed late while the surface moves on the secondary path's clearances.
  - id: speed-gain-third
    title: Speed-loop gain a third of the design
    change: {scale: {control.speed_gain_scale: 0.3333333333}}
    fault: >-
      The speed PI gains loaded into the EMCU are a third of the designed ones (a gain scaling error): the loop crosses
      over lower with the PI zero where it was, so it lags the command and loses phase margin.
  - id: speed-integral-lost
    title: Speed-loop integral action lost
    change: {set: {control.speed_integral_scale: 0.0}}
    fault: >-
      The speed PI's integrator is clamped at zero (an anti-windup limit configured as 0, or the integral gain not
      loaded): the loop is proportional only, so under load it holds a steady speed error proportional to the load
      torque instead of driving it to zero, while its dynamics and margins barely change.
  - id: current-limit-low
    title: Drive current limit 40 % low
    change: {scale: {motor.I_max: 0.6}}
    fault: >-
      The MCE's current limit is configured at 9 A instead of 15 A (or a derated power stage): the motor cannot make
      the torque that slips the torque limiter, nor the torque that trims against the full load.
  - id: load-path-soft
    title: Primary load path 2 x softer
    change: {scale: {load_path.k_ds: 0.5, load_path.k_p_u: 0.5, load_path.k_p_l: 0.5}}
    fault: >-
      Softer disk springs and no-back contact (wrong spring grade, or a cracked housing): the primary load path
      deflects twice as much under the same thrust, closer to the tie-bar clearance the load path monitor watches.
  - id: gear-backlash-3deg
    title: Gear backlash 3 deg at the gearbox output
    change: {with: ["gear_backlash:backlash_deg=3"]}
    fault: >-
      Worn gear teeth or a wrongly shimmed gear train: 3 deg of backlash at the gearbox output, so the motor angle
      runs ahead of the screw angle by up to 3 deg at every reversal of the torque.
  - id: noback-disks-oiled
    title: No-back friction disks oil-contaminated (0.2 x friction)
    change: {scale: {noback.mu_s: 0.2, noback.mu_c: 0.2}}
    fault: >-
      A leaking seal floods the no-back's dry friction disks with grease or hydraulic fluid: their friction falls to
      about a fifth (0.2 x mu_s, mu_c), below what it takes to hold the back-driving torque of the limit load.
  - id: noback-disks-glazed
    title: No-back friction disks glazed (0.25 x friction)
    change: {scale: {noback.mu_s: 0.25, noback.mu_c: 0.25}}
    fault: >-
      Partly contaminated or glazed no-back friction disks: static and kinetic friction fall to a quarter, just
      below what holds the back-driving torque of the limit load, so the surface creeps (about 10 um/s at 40 kN)
      rather than running away as with the oiled disks: the hold drift is a graded figure, not 0 or a runaway.
  - id: lvdt-threshold-low
    title: Load path monitor threshold 60 % low
    change: {scale: {monitor.lvdt_threshold: 0.4}}
    fault: >-
      The LVDT monitor's clearance-variation threshold is configured at 1.16 mm instead of 2.9 mm (a wrong constant, or the
      LVDTs rigged with their null 1.7 mm off): the primary path's normal deflection under load is then taken for a failure.
  - id: disk-springs-undamped
    title: Disk-spring stacks with 30 % of the specified damping
    change: {scale: {load_path.d_ds: 0.3}}
    fault: >-
      The no-back's preload disk-spring stacks are assembled greased (or stacked in series where parallel pairs were
      specified), so the interleaf friction that damps the THS mass on the stacks falls to about 30 % (1.2e4 N*s/m per
      stack): the surface speed rings at every speed or load step in the preload zone.
  - id: jam-angle-threshold-x3
    title: Jam monitor position threshold 3 x nominal
    change: {scale: {monitor.jam_angle_threshold: 3.0}}
    fault: >-
      The jam monitor's motor / RVDT position discrepancy threshold is configured at 6 deg instead of 2 deg (a units
      or scaling error in the EMCU software): the position criterion, which catches a slow sustained limiter slip,
      fires later, and a jam is left to the speed criterion.
    equivalent: >-
      The jam monitor has two criteria on the same two sensors, and on every jam of the evidence the 2 deg position
      criterion decides first; at 6 deg the speed criterion (10 r/min held 0.02 s) decides instead, 12.8 ms later on the
      external jams and 9.9 ms later on the internal one (verify mutate figures: SAF-011 worst detection time 0.2985 ->
      0.3113 s of 0.4 s, travel 4.383 -> 4.464 mm of 5.5 mm; SAF-012 0.0047 -> 0.0146 s of 0.2 s; the internal-jam sweep
      still finds no undetected-harmful magnitude). Every jam is still detected by the jam monitor within its bounds, so
      it violates no requirement's intent; the mutant jam-monitor-inhibited, which removes both criteria, is killed.
  - id: jam-persistence-x10
    title: Jam monitor persistence 10 x nominal
    change: {scale: {monitor.jam_time_threshold: 10.0}}
    fault: >-
      The jam monitor's confirmation time is 0.2 s instead of 0.02 s (a wrong software constant): the speed
      discrepancy must be held ten times longer before the speed criterion declares a jam.
    equivalent: >-
      The persistence belongs to the speed criterion only, and on every jam of the evidence the 2 deg position criterion
      decides first (THSA-SAF-011's rationale): every detection time and travel is unchanged to the last digit (SAF-011
      worst 0.2985 s, 4.383 mm; SAF-012 0.0047 s), and no nominal run comes near the speed threshold (SAF-004: no false
      alarm). With the position criterion removed as well the speed path alone detects 12.8 ms after it (SAF-011's
      rationale), so a 0.2 s persistence would then matter; as a single fault it violates no requirement's intent.
  - id: jam-monitor-inhibited
    title: Jam monitor inhibited (neither criterion can fire)
    change: {set: {monitor.jam_speed_threshold: 1000000.0, monitor.jam_angle_threshold: 1000000.0}}
    fault: >-
      The EMCU flight software is loaded with the jam monitor inhibited (a ground-test or maintenance configuration
      left in, or both thresholds at their out-of-range default): neither the speed nor the position discrepancy can
      declare a jam, so a jam is seen, if at all, by the load path monitor once the primary path has deflected.
  - id: load-path-monitor-inhibited
    title: Load path monitor inhibited
    change: {set: {monitor.lvdt_threshold: 1000000.0}}
    fault: >-
      The EMCU flight software is loaded with the LVDT load path monitor inhibited (a ground-test configuration left
      in, or the threshold at its out-of-range default): a primary load path failure is never declared by it, and the
      surface moves on the secondary path's clearances unless another monitor freezes it.

# Criteria no mutant of this catalogue should fail, each with the figures that say why (verify mutate lists
# every other unfailed criterion as "criterion cannot fail").
justified_criteria:
  THSA-PER-002 gain_margin_db: >-
    The loop's gain margin is 36.2 dB on the compliant plant with the gains as loaded (the 180 deg crossing lies
    above the current loop and the EMCU delay), so only a loop gain about 65 x too high reaches the 6 dB limit. The
    design faults that move it stay far from that (analysis-speed-loop-margins): speed gains x3 26.7 dB, a third
    45.8 dB, the EMCU sample period x5 23.5 dB, a motor inertia a tenth of Table 2's 17.2 dB; the phase margin of the
    same analysis is what the gain error speed-gain-third fails (41.1 deg of 45).
  THSA-SAF-005 peak_motor_torque_Nm: >-
    Two independent protections hold the motor torque at a jam, and no single design fault defeats both: the torque
    limiter slips first (5.18 N*m at the motor on the worst jam case, jam-up-compression; 5.77 N*m with the limiter
    set 30 % high, limiter-high), and the current limit caps k_t * i at 5.7 N*m (limiter seized, gearbox.T_tl = 10 kN*m:
    5.89 N*m at 15.5 A, the current loop's 3 % overshoot). The 6.27 N*m bound is exceeded only when both fail
    (limiter seized and the current limit 30 % high: 7.55 N*m at 19.9 A, paper-5.3-jam), a double fault outside a
    single-mutant catalogue. The criterion stays as the check of that double barrier (verify simulate paper-5.3-jam
    --set gearbox.T_tl=10000 --set motor.I_max=19.5).
