id: THSA-PER-001
title: Trim speed tracking in every operating quadrant
text: >-
  The THSA shall follow the FCC trim speed command with a maximum tracking error not exceeding
  40 % and a mean tracking error not exceeding 1 % of the commanded speed amplitude, in each of the
  four operating quadrants (trim up or down, tensile or compressive load) up to 20 kN and under the
  paper's triangular load and triangular speed profiles up to 29 kN, for commands within 15 mm/s and
  the EMCU trim-acceleration limit of 26 mm/s^2.
rationale: >-
  E_vmax is dominated by the transients at load reversal and at ratchet state switching (no-back
  friction steps and pawl clearance). The paper's full model peaks at 31.8 % (Table 3) against a
  measured 29.9 %; 40 % leaves about 25 % of the full-model value as allowance for model error while
  still catching a speed loop that loses authority under aiding load. A mean error of 1 % of
  15 mm/s (0.15 mm/s) bounds the surface position drift over a 10 s trim to 1.5 mm, which the
  FCC's outer position loop absorbs; the measured mean errors of Tables 3-4 are 0.01-0.19 %.
  The EMCU shapes the command to at most 26 mm/s^2 (control.a_cmd, calibrated to the Table 3 row
  without load-path compliance): sustained command slopes beyond it are not followed by design and
  are outside this requirement (exploration found a 30 mm/s^2 triangle reaching 46 %); the paper's
  30 mm/s^2 ramps of section 5.1 stay in the evidence because they are short. E_vmax (the FCC's view,
  command vs trim speed) is split in every case into the shaper's lag (E_shaper_max_pct, by design)
  and the drive's own tracking of the shaped reference (E_drive_max_pct, judged separately): the
  quadrant cases command 26 mm/s^2 ramps, within the stated scope, so their error is the drive's and
  differs between aiding and opposing loads (7.9 % and 4.9 % on the shipped model), where their former
  30 mm/s^2 ramps gave 13.38 % in all four, the shaper's lag alone.
  On the section 5.1 scenario E_vmax rests on the damping of the disk-spring stacks (load_path.d_ds, a
  stand-in eq. 7 does not have: 70.5 % with none, 35.1 % at the fitted 4e4 N*s/m, 40 % at ~2.6e4): that
  damping is a specified property of the component, derived requirement THSA-PER-003 (at least 3.0e4 per
  stack, checked by its sinusoidal load test), and the tolerance campaign draws it over what that
  specification admits, so the verdict does not rest on the fitted value.
type: performance
level: system
method: test
source: paper section 5.1-5.2, Tables 3 and 4
criteria:
  - metric: E_vmax_pct
    op: "<="
    threshold: 40.0
    unit: "%"
  - metric: E_vmean_pct
    op: "<="
    threshold: 1.0
    unit: "%"
  - metric: E_drive_max_pct
    op: "<="
    threshold: 40.0
    unit: "%"
  # Temporal forms (issue 15): the E_vmax bound as an invariance over the tracking samples (the
  # report gives the time of the worst error), and settling: once the command has been constant for
  # 0.3 s the error is back within 2 % of the amplitude and stays there while it stays constant.
  - name: tracking-error-bound
    pattern: invariance
    assume: tracking
    condition: abs(speed_error_pct) <= 40
  - name: settles-on-constant-command
    pattern: settling
    trigger: cruising
    signal: speed_error_pct
    band: 2.0
    within_s: 0.3
    cases: [track-up-tension, track-down-tension, track-up-compression, track-down-compression]
verified_by:
  - track-up-tension
  - track-down-tension
  - track-up-compression
  - track-down-compression
  - paper-5.1-triangular-load
  - paper-5.2-triangular-speed
scope_decision:
  - counterexample: verification/cases/found/found-thsa-per-001-bd72c47a.yaml
    old: "... under the paper's triangular load and triangular speed profiles up to 29 kN."
    new: "... under the paper's triangular load and triangular speed profiles up to 29 kN, for commands within 15 mm/s and the EMCU trim-acceleration limit of 26 mm/s^2."
    reason: >-
      Exploration found sustained command slopes beyond the EMCU's 26 mm/s^2 shaping (a 30 mm/s^2 triangle
      reaching 46 %); the shaper does not follow them by design, so they were taken out of scope (commit 66e3fa3).
      The quadrant cases then still commanded 30 mm/s^2 ramps, outside the new scope: issue 11 moved them to 26 mm/s^2.
depends_on: [control.a_cmd, control.omega_c, control.speed_gain_scale, load_path.d_ds]
reviewed: "43f5e4ffe12f2d78"
exploration:
  strategy: tracking
  duration_s: [6, 10]
  load_N: [-20000, 20000]
  min_abs_load_N: 1000
  speed_mm_s: [10, 15]
  accel_mm_s2: 26
  command_shapes: [trapezoid, triangle, sine, steps]
  load_shapes: [constant]
  examples: {ci: 60, deep: 3000}
