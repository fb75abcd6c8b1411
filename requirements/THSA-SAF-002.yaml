id: THSA-SAF-002
title: Primary load path failure detected and surface frozen on the secondary path
text: >-
  When the primary load path fails, the EMCU load path monitor shall detect the failure within
  0.1 s, and the THSA shall hold the surface frozen on the secondary load path with a post-freeze
  surface motion of at most 0.1 mm.
rationale: >-
  After a primary path disconnection the secondary path clearances (b_tb, b_rn) close and the LVDTs
  see the clearance variation; the monitor fires above 2.9 mm for 0.05 s (parameter file, assumed;
  the tie-bar clearance is 3.2 mm, a design decision of THSA-SAF-004), so detection is bounded by the
  time to travel the clearance under load (about 7 ms at 29 kN) plus 0.05 s: 0.057 s in paper-5.3,
  inside 0.1 s. The failure is dormant-critical (the secondary path has no further redundancy), so the
  surface must be frozen at once; 0.1 mm is the same hold limit as for jams. The secondary path must
  then carry the limit load while the surface is held: in the paper-5.3 case the applied load is a
  constant 29 kN tension, so the smallest force through the secondary path from 0.1 s after both
  brakes engaged to the end of the run must be at least 95 % of 29 kN (27.55 kN; 5 % for what is left
  of the freeze's transient and for the load measurement of a rig). A secondary path that carries less
  means the surface is held by something the design does not count on, or the case no longer applies
  the limit load. The path's peak force is not the criterion: it is the impact as the tie-bar clearance
  closes (97.5 kN here with the 3.2 mm tie bar, and 37.1 kN even with a tenth of the load), so it passed a
  weakened case.
type: safety
level: system
method: test
source: paper section 3.4 and section 5.3 (Fig. 17)
criteria:
  - metric: detected
    op: "=="
    threshold: true
  - metric: monitor
    op: "=="
    threshold: load_path
  - metric: detection_time_s
    op: "<="
    threshold: 0.1
    unit: s
  - metric: frozen
    op: "=="
    threshold: true
  - metric: post_freeze_drift_mm
    op: "<="
    threshold: 0.1
    unit: mm
  - metric: secondary_path_held_force_N
    op: ">="
    threshold: 27550.0
    unit: N
    cases:
      - paper-5.3-load-path-failure
  # Temporal forms (issue 15): detection within the bound and the secondary path carrying the load
  # from then on; and no detection before the failure (no false alarm of the load path monitor).
  - name: detect-and-carry
    pattern: response
    trigger: rise(fault_active)
    response: always(load_path_monitor_fired and abs(f_sec) >= 0.9 * abs(load_force_N))
    within_s: 0.1
    signals:
      f_sec: {channel: secondary_path_force_N, unit: N, scale: 29000.0}
  - name: no-detection-before-failure
    pattern: precedence
    trigger: fault_active
    event: monitor_fired
verified_by:
  - paper-5.3-load-path-failure
depends_on: [monitor.lvdt_threshold, monitor.lvdt_time_threshold, load_path.b_tb]
reviewed: "8815389a1573a83c"
