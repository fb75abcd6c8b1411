id: tolerances
title: Manufacturing tolerances of the no-back, the load path and the screw-nut
description: >-
  Friction of the no-back disks, their preload, the load-path backlash and no-back contact
  stiffnesses and the screw-nut friction spread over their manufacturing tolerances, run through
  the paper's two scenarios, the four tracking quadrants and the two limit-load holds. The
  question is not "can it fail" (verify explore) but "how likely, and what drives it".
# 3000: zero failures in N samples bounds P(violation) by 1 - 0.05^(1/N) at 95 %, which is below
# the 1e-3 targets only from N = 2995.
samples: 3000
seed: 20261212
design: lhs
# 5e-5 s is within 0.5 % of the default 2e-5 s step on every paper index and 2.5x faster.
dt_s: 5.0e-5
config: full
requirements:
  THSA-PER-001: {target: 1.0e-3, confidence: 0.95}   # speed tracking
  THSA-SAF-003: {target: 1.0e-3, confidence: 0.95}   # irreversibility
  THSA-SAF-004: {target: 1.0e-3, confidence: 0.95}   # no false alarm of the monitors
scenarios:
  - paper-5.1-triangular-load
  - paper-5.2-triangular-speed
  - track-up-tension
  - track-down-tension
  - track-up-compression
  - track-down-compression
  - hold-tension-limit-load
  - hold-compression-limit-load
parameters:
  # Design decision (THSA-SAF-004, issue 11), second round. First round: lining 10 % (3 sigma) after run-in, not 20 % (at 20 % the
  # campaign found P(false alarm) ~0.06). Its 3000-sample run (seed 20261212) still gave 2/3000 false alarms (upper bound
  # 0.0021 > 1e-3), both on 5.2 with mu_s +9.2-9.7 % and screw.f_c +19.5-20 %: the screw-nut friction adds to the no-back's
  # breakaway at the 29 kN reversal, the 185 N*m limiter slips 1.7 deg and the jam monitor's 2 deg position criterion fires.
  # Budget with f_c in it (5.2, dt 5e-5): f_c +20 % -> the limiter slips from mu_s +8 %, the alarm fires from +9.3 %.
  # Decision: every no-back's breakaway torque is screened at acceptance (after run-in) to <= nominal +7 %; with 1 % for the
  # measurement, no accepted unit exceeds +8 %. The lining process keeps its 10 % at 3 sigma (sigma 3.33 %); the screen cuts
  # the high tail, so mu_s is drawn normal, sigma 2.333e-4 m, truncated at [-10 %, +8 %]. T_tl cannot rise instead: 195 N*m
  # lets a jam deflect the primary path 2.38 mm, past the 2.3 mm LVDT threshold (THSA-SAF-011 needs the jam monitor).
  # Result after both decisions (3000 samples, seed 20261212, 2026-12-15, 1311 s on 2 workers): SAF-004 demonstrated, 0/3000,
  # P <= 0.000998 at 95 % (29 samples drew mu_s above +7 %, 7 of them with f_c above +15 %; max mu_s +7.99 %);
  # PER-001 demonstrated, 0/3000 (worst: sample 484, d_ds 2.89e4, E_vmax 39.1 % on 5.1, margin +0.022; d_ds rho +0.93);
  # SAF-003 demonstrated, 0/3000. No sample errored.
  noback.mu_s:     {distribution: normal, bounds: [6.3e-3, 7.56e-3], sigma: 2.333e-4, reason: "friction disk lining, static: process 3 sigma = 10 % after run-in; breakaway torque screened at acceptance to <= +7 % (+1 % measurement), so truncated at -10 % / +8 % (THSA-SAF-004)"}
  noback.mu_c:     {distribution: normal, tolerance: 10%, reason: "friction disk lining, kinetic; 3 sigma = 10 % (same specification)"}
  noback.F_p:      {distribution: uniform, tolerance: 10%, reason: "disk spring preload, set at assembly"}
  load_path.b_pb:  {distribution: uniform, bounds: [0.65, 0.85], reason: "load-path backlash within its drawing tolerance (mm)"}
  load_path.k_p_u: {distribution: triangular, tolerance: 15%, reason: "upper no-back contact stiffness"}
  load_path.k_p_l: {distribution: triangular, tolerance: 15%, reason: "lower no-back contact stiffness"}
  screw.f_c:       {distribution: uniform, tolerance: 20%, reason: "ball screw-nut Coulomb friction, lubrication and wear"}
  # Design decision (THSA-PER-003, derived from THSA-PER-001, issue 11): the disk-spring stack damping, a stand-in eq. 7 does
  # not have (full.yaml: calibrated to Table 3's 31.8 %), decides PER-001 on 5.1 alone (E_vmax 39.9 % at 2.6e4, 38.1 % at 3e4;
  # the other tolerances move it by 0.02 points; the load delay below adds up to 0.75 points in a narrow window near 0.40 s,
  # which its rho -0.01 cannot show: 38.87 % at 3e4, 39.24 % at 2.85e4, dt 5e-5). Over its declared range [2e4, 8e4] the
  # 3000-sample run failed PER-001 in 294/3000 samples (every one below ~2.6e4; SAF-003 0/3000 demonstrated). It is now
  # a specified property of the stacks: >= 3.0e4 per stack, measured at acceptance by the sinusoidal load test of PER-003
  # (case load-path-damping-test). Drawn over what the specification admits: the minimum less 5 % for the measurement, up to
  # the top of the declared range (more damping only lowers E_vmax).
  load_path.d_ds:  {distribution: uniform, bounds: [28500.0, 80000.0], reason: "disk-spring stack damping (interleaf friction), a stand-in calibrated to Table 3's 31.8 %, specified >= 3.0e4 per stack (THSA-PER-003) and measured at acceptance within 5 %"}
conditions:
  # The 5.1 case's load delay (0.75 s) is a case-level stand-in for the load generator's bounded dynamics (section 5.1),
  # fitted to Table 3's t_bf,l, which it shifts one to one (issue 11). It has no physical basis of its own, so it is
  # carried from an ideal generator (no lag) to twice the fitted lag: the range states what is not known, not a tolerance.
  paper-5.1-triangular-load:load.delay_s: {distribution: uniform, bounds: [0.0, 1.5], reason: "load generator lag of the 5.1 rig, a stand-in fitted to Table 3's t_bf,l (0.75 s); 0 = ideal generator, 1.5 s = twice the fitted lag"}
