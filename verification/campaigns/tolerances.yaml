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
# No dt_s: every run takes the configuration's own step and solver (the adaptive one, whose time does not
# depend on solver.dt: 9.0 ms at 2e-5 s, 9.2 ms at 5e-5 s on 5.1; the fixed kernel's 5e-5 s, the former
# setting here, was 0.7-1.7 % off dt/8 on the paper indexes, the adaptive solver at 2e-5 s 0.03-0.13 %).
config: full
requirements:
  THSA-PER-001: {target: 1.0e-3, confidence: 0.95}   # speed tracking
  THSA-SAF-003: {target: 1.0e-3, confidence: 0.95}   # irreversibility
  THSA-SAF-004: {target: 1.0e-3, confidence: 0.95}   # no false alarm of the monitors
  THSA-SAF-011: {target: 1.0e-3, confidence: 0.95}   # external jam detected by the jam monitor (the limiter / tie-bar budget's other side)
scenarios:
  - paper-5.1-triangular-load
  - paper-5.2-triangular-speed
  - track-up-tension
  - track-down-tension
  - track-up-compression
  - track-down-compression
  - hold-tension-limit-load
  - hold-compression-limit-load
  # The jam side of the torque-limiter budget (THSA-SAF-011): the limiter's high end and the soft load-path corner deflect the
  # primary path furthest towards the LVDT threshold and the tie bar; down loads the softer upper no-back contact, and 5 mm/s is
  # where the LVDT sees that deflection longest before the jam monitor decides.
  - jam-down-tension
  - jam-down-tension-slow
parameters:
  # Design decision (THSA-SAF-004, issue 11), third round. Rounds 1-2 (lining 10 % at 3 sigma; breakaway screened to +7 %, +1 %
  # measurement) demonstrated SAF-004 only with the torque limiter exactly at its 185 N*m: at the screened corner (mu_s +8 %, f_c
  # +20 %) the 5.2 breakaway reaches 185.0 N*m, and a limiter 1.6 % low (182 N*m) slips and the jam monitor fires. That slip is not
  # bounded: with the position criterion off it runs to 17 deg and the speed criterion fires, i.e. the drive cannot break the
  # no-back loose, so no jam criterion can call it harmless. And the jam side had no room either: with the load-path tolerances at
  # their soft corner (k_p_u, k_p_l -15 %, b_pb 0.85 mm) a jam at 185 N*m deflects the primary path 2.61 mm, past Table 2's 2.5 mm
  # tie-bar clearance, and at 5 mm/s (jam-down-tension-slow) the LVDT stays above 2.3 mm for 88 ms before the limiter slips, so the
  # load-path monitor declared the jam (against THSA-SAF-011). Decision (dt 5e-5 s figures in full.yaml):
  #   - gearbox.T_tl 192 N*m, set on a torque bench at acceptance to +/-3 % (uniform below, the setting's own tolerance);
  #   - breakaway screened at acceptance to nominal +5 % (was +7 %), the measurement N(0, 0.5 %): mu_s below is the lining's
  #     process law times P(measured <= +5 %); bounded at +6.5 % (the screen plus 3 measurement sigma); the 5.2 breakaway with
  #     f_c +20 % is 179.7 N*m at +5 %, 182.7 N*m at +6.5 %, under the limiter's low end 186.2 N*m;
  #   - load_path.b_tb 3.2 mm (Table 2: 2.5) and monitor.lvdt_threshold 2.9 mm (was 2.3): the worst jam deflection at the limiter's
  #     high end (197.8 N*m) with the soft corner is 2.73 mm (jam-down-tension-slow), travel 5.12 mm <= 5.5 mm; a primary failure
  #     is detected in 0.057 s.
  # Gear efficiency is drawn too (fitted: 0.589 on 5.1 alone, 0.658 on 5.2 alone; +/-0.035 about 0.625).
  # Result after the third round (3000 samples, seed 20261212, 2026-12-15, 1315 s on 2 workers, `verify campaign tolerances
  # --jobs 2`): PER-001, SAF-003, SAF-004 and SAF-011 each 0/3000, P(violation) <= 0.000998 at 95 %, demonstrated; no sample
  # errored. SAF-004: 21 samples drew mu_s above the +5 % screen (max +5.99 %), the closest to the limiter (186.8 N*m with
  # mu_s +5.45 %, f_c +14.5 %) raised no alarm. SAF-011: every jam declared by the jam monitor; worst travel 5.04 mm of 5.5
  # (sample 1310: jam-down-tension-slow, T_tl 196.7, b_pb 0.84 mm, k_p_u -12 %; b_pb rho -0.73, k_p_u +0.50, T_tl -0.24);
  # 15 mm/s detection at most 0.331 s of 0.4. PER-001 worst E_vmax 39.16 % (sample 424, d_ds 2.88e4).
  gearbox.T_tl:    {distribution: uniform, tolerance: 3%, reason: "torque limiter slip torque, set on a torque bench at acceptance to +/-3 % (THSA-SAF-004 design decision)"}
  gearbox.eta:     {distribution: uniform, tolerance: 0.035, reason: "gear efficiency, fitted (tools/calibrate.py --cross: 0.589 on 5.1, 0.658 on 5.2); the half spread of the two fits"}
  noback.mu_s:     {distribution: normal, sigma: 2.333e-4, bounds: [6.3e-3, 7.455e-3], screen: {limit: 7.35e-3, sigma: 0.5%}, reason: "friction disk lining, static: process 3 sigma = 10 % after run-in (truncated at -10 %); breakaway measured at acceptance (sigma 0.5 %) and accepted up to nominal +5 %; bounded at the screen plus 3 measurement sigma (THSA-SAF-004)"}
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
