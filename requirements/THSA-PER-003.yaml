id: THSA-PER-003
title: Damping of the disk-spring stacks of the primary load path
text: >-
  The preload disk-spring stacks of the no-back (upper and lower), in parallel inside the preload
  zone, shall give the primary load path an equivalent viscous damping of at least 6.0e4 N*s/m in a
  sinusoidal load test at the axial mode (15 Hz, +/-500 N, drive held by the power-off brakes).
rationale: >-
  Derived requirement: a design decision, not a requirement of the aircraft. THSA-PER-001's E_vmax on
  the paper's section 5.1 scenario is decided by the damping of the disk-spring stacks: in the
  preload zone of eq. 7 the THS mass rides on 2 k_ds alone and rings at about 15 Hz whenever the
  speed or the load steps ("this poor stiffness ... leads to the oscillation of surface speed",
  section 5.1), and eq. 7 gives the spring branch no damping. The model carries it as the stand-in
  load_path.d_ds (interleaf friction of the stacks; 4e4 N*s/m per stack fitted to Table 3's 31.8 %),
  and E_vmax on 5.1 depends on it most: 70.5 % with none, 39.9 % at 2.6e4, 38.1 % at 3.0e4, 35.1 %
  at 4e4, while the tolerances move it by 0.02 points (friction +/-10 %, preload +/-10 %, backlash,
  f_c +20 %). The load generator's lag (the 5.1 case's stand-in delay, drawn over [0, 1.5] s) adds up
  to 0.75 points in a narrow window where the load's apex meets the speed reversal (dt 5e-5: 38.87 % at
  3.0e4 with 0.4075 s, 39.24 % at 2.85e4; 38.12 % and 38.76 % at the fitted 0.75 s); the campaign's
  Spearman rho (-0.01) cannot see an effect that is not monotonic. The 3000-sample campaign over the stand-in's declared range [2e4, 8e4]
  failed PER-001 in 294/3000 samples, every one below ~2.6e4. Rather than let one fitted number
  carry the verdict, the stacks' damping becomes a specified property of the component: at least
  3.0e4 per stack (E_vmax 38.1 % on 5.1 at the fitted lag, 38.9 % at the worst lag: 1.1 points under
  PER-001's 40 %; 39.2 %, 0.8 points, at the admitted 2.85e4), measured on each stack
  pair at acceptance with this test; the campaign draws d_ds from what the specification admits,
  2.85e4 (the minimum less 5 % for the uncertainty of the hysteresis-loop measurement) to 8e4 (the
  top of the stand-in's declared range; more damping only lowers E_vmax). On the model the test
  reads the stand-in back (its stacks are linear dampers, c_eq = 2 d_ds): the evidence that counts
  is PER-001 holding over the admitted range (campaign `tolerances`); the test is the check a real
  stack must pass, where the interleaf friction is hysteretic and its equivalent damping depends on
  amplitude and frequency, which is why the test fixes both at the mode and at a preload-zone
  amplitude. If PER-001's threshold or the 5.1 scenario change, the minimum is re-derived the same
  way. The text states what the test measures, the pair in parallel (it said "each stack ... at
  least 3.0e4 N*s/m: the primary load path ... at least 6.0e4", while the criterion judged the sum):
  the 3.0e4 per stack is the allocation to the stack's own component specification, checked on a
  fixture at the stack supplier, which this model cannot show because its two stacks share one
  load_path.d_ds.
type: performance
level: subsystem
method: test
source: "paper section 3.2, eq. (7) and Table 2 (k_ds, F_p); section 5.1 and Table 3 (surface speed oscillation, E_vmax); derived from THSA-PER-001"
parents:
  - THSA-PER-001
criteria:
  - metric: load_path_damping_Ns_m
    op: ">="
    threshold: 60000.0
    unit: N*s/m
verified_by:
  - load-path-damping-test
depends_on: [load_path.d_ds, load_path.k_ds, noback.F_p, control.a_cmd]
model_evidence:
  kind: readback
  reason: >-
    On the model the test reads the stand-in back: the stacks are linear dampers, so the hysteresis loop gives
    c_eq = 2 load_path.d_ds whatever the design, and only a change of that parameter (the disk-springs-undamped
    mutant) can fail it. The pass says the shipped stand-in meets the specification, not that a stack does; the
    evidence that the minimum is enough is THSA-PER-001 over the admitted range (campaign tolerances), and the
    evidence that a stack meets it is this test on the real stack pair at acceptance.
reviewed: "320c4546339f3d7e"
