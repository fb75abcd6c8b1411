id: THSA-SAF-013
title: Free play of the held actuator at a load reversal
text: >-
  With the motor unpowered, a reversal of the aerodynamic load through zero, up to limit load
  (40 kN) either way, shall turn the screw by at most 0.05 mm of nut travel while the power-off
  brakes are engaged (the held state between trim commands and the fail/frozen state), and by at
  most 0.30 mm while both brakes are released and the no-back alone holds the surface; so shall a load
  applied to the unloaded actuator with the no-back alone; after that lost motion the drive train holds
  (THSA-SAF-003 bounds the drift under a load that keeps its sign).
rationale: >-
  Free play of a control surface and its actuation is a flutter matter: the flutter substantiation
  (CS/FAR 25.629, AC 25.629-1B) is shown with the free play of the surface's attachment, worn states
  included, and limit-cycle oscillation grows with it. An irreversible trim actuator adds the lost
  motion of its drive train when the load reverses: the gear train's backlash and mesh compliance
  when the brakes hold, the no-back's pawl clearance when the no-back alone holds (paper section
  3.3: the circumferential clearance between pawl and ratchet "directly affect[s] the actuator
  uncontrolled displacement"). The thresholds are assumed engineering allocations at the nut, not
  values read from the model; the aircraft's flutter analysis would set the real ones from the
  surface geometry, which the paper does not give. 0.05 mm for the braked hold (1.5 deg of screw
  angle), the state the surface flies in, is a build-up of the drive train at its wear limit, not a
  figure of any model run or mutant: the ball nut is preloaded (no backlash, screw.b_sn = 0); the
  gearbox output backlash is assumed 0.5 deg new (gearbox.backlash) with a wear limit of twice that,
  1.0 deg (gearbox.backlash_wear_limit, a parameter), which a reversal crosses flank to flank (1.0 /
  360 x 12 mm lead = 0.033 mm); the mesh and brake compliance under a limit-load reversal adds
  0.006 mm (Table 2's k_g); sum 0.039 mm, allocated 0.05 mm with 25 % for the spread of the
  compliances. The build-up is evidence, not only arithmetic: analysis-braked-free-play-worn runs the
  braked reversal at the wear limit with the mesh starting on each flank in turn (where a trim in
  either direction leaves it when the brakes engage; the case field initial.mesh) and gives 0.0386 mm
  on the worse flank (0.0061 mm on the other); freeplay-braked-reversal runs the shipped gear train
  with the mesh centred. A wear limit of 1.5 deg would fail it (0.0551 mm); the gear-backlash-3deg
  mutant (three times the wear limit) fails it by a factor 2 (0.105 mm). 0.30 mm (9 deg of
  screw angle) for the no-back alone is a failure-condition allocation: the no-back holds alone only
  after both brakes have lost their hold (or in the ground test of the no-back), for which the
  flutter clearance is shown with the larger free play of the failed state (25.629(d)). The item
  bounds the screw's rotation (RVDT), not the axial deflection of the primary load path: the disk-spring
  zone of eq. 7 (+/- b_pb carried by k_ds) deflects against a restoring force, a stiffness of the load
  path (Table 2's design), not free play. The case freeplay-noback-slow-take-up is the counterexample
  exploration found to THSA-SAF-003 (131 um after the load settled): a reversal to a light load takes
  the pawl clearance up slowly, and this item is where that motion is bounded (see THSA-SAF-003's
  scope decision). The same take-up follows a light load applied to the unloaded actuator, where both
  pawls sit inside their clearance: freeplay-noback-light-load-from-rest (THSA-SAF-003's second
  counterexample, 550 N: the screw turns for 43 s, 0.203 mm, then the pawl blocks) runs it to its end;
  its 120 s are long enough that a screw that kept turning at the take-up's speed would exceed 0.30 mm.
type: safety
level: system
method: test
source: "paper section 3.3 and 3.3.2 (no-back pawl clearance, eq. 8-9), section 2 (power-off brakes); CS/FAR 25.629 and AC 25.629-1B (free play in the flutter substantiation); thresholds assumed"
criteria:
  - metric: reversal_lost_motion_mm
    op: "<="
    threshold: 0.05
    unit: mm
    cases: [freeplay-braked-reversal, analysis-braked-free-play-worn]
  - metric: reversal_lost_motion_mm
    op: "<="
    threshold: 0.30
    unit: mm
    cases: [freeplay-noback-tension-to-compression, freeplay-noback-compression-to-tension, freeplay-noback-slow-take-up,
            freeplay-noback-light-load-from-rest]
verified_by:
  - freeplay-braked-reversal
  - analysis-braked-free-play-worn
  - freeplay-noback-tension-to-compression
  - freeplay-noback-compression-to-tension
  - freeplay-noback-slow-take-up
  - freeplay-noback-light-load-from-rest
depends_on: [noback.clearance, gearbox.backlash, gearbox.backlash_wear_limit, noback.T_rw, gearbox.k_g, screw.b_sn]   # the rationale quotes the clearance, the freewheel friction and the braked build-up
reviewed: "6f6fa7f61fa20769"
