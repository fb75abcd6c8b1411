id: THSA-SAF-011
title: External jam detected and surface frozen
text: >-
  When the control surface is locked by an external jam in any operating quadrant, the EMCU jam
  monitor shall detect it before the screw has travelled 5.5 mm (nut-equivalent) beyond the jam, and
  within 0.4 s at the 15 mm/s trim speed, and the THSA shall hold the surface frozen with a
  post-freeze surface motion of at most 0.1 mm.
rationale: >-
  With the nut locked, the screw first keeps turning and walks axially through the compliant load
  path (eq. 7: up to 2 x b_pb of backlash on the disk springs, then the no-back contact stiffness)
  until its thrust reaches the torque-limiter setting; only then does the limiter slip and the
  RVDT / motor-speed discrepancy appear. At 15 mm/s that walk takes up to (2 b_pb + 2.3 mm) / 15 mm/s
  ~ 0.25 s; the monitor then needs 10 r/min held for 0.02 s behind a 5 ms filter (parameter file,
  assumed). The walk cannot exceed the tie-bar clearance on both sides, 2 b_tb = 5 mm, after which
  the secondary path takes the thrust and the limiter must slip; 5.5 mm adds the monitor latency
  (25 ms at 15 mm/s). The bound is a travel, not a time, because the walk takes longer the slower
  the trim (exploration: 0.57 s at 5 mm/s, for 2.7 mm of travel); at the 15 mm/s of the quadrant
  cases 0.4 s bounds the worst quadrant (0.29 s on the shipped model) with margin. The monitor
  must be the jam monitor, not the load-path monitor, so that maintenance is pointed at the jam.
  0.1 mm at the nut is below the position resolution the FCC trims with and is the fail-frozen hold
  limit of issue 4.
type: safety
level: subsystem
method: test
source: paper section 3.4 and section 5.3 (Fig. 16)
parents:
  - THSA-SAF-001
criteria:
  - metric: detected
    op: "=="
    threshold: true
  - metric: monitor
    op: "=="
    threshold: jam
  - metric: detection_travel_mm
    op: "<="
    threshold: 5.5
    unit: mm
  - metric: detection_time_s
    op: "<="
    threshold: 0.4
    unit: s
    cases: [paper-5.3-jam, jam-up-tension, jam-down-tension, jam-up-compression, jam-down-compression]
  - metric: frozen
    op: "=="
    threshold: true
  - metric: post_freeze_drift_mm
    op: "<="
    threshold: 0.1
    unit: mm
verified_by:
  - paper-5.3-jam
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
scope_decision:
  - counterexample: verification/cases/found/found-thsa-saf-011-5953e554.yaml
    old: "... the EMCU jam monitor shall detect it within 0.4 s of the jam ..."
    new: "... shall detect it before the screw has travelled 5.5 mm (nut-equivalent) beyond the jam, and within 0.4 s at the 15 mm/s trim speed ..."
    reason: >-
      Exploration found a jam at 5 mm/s detected after 0.57 s: the screw must walk through the compliant load path
      before the limiter slips, which takes longer the slower the trim, so the bound became a travel (2 b_tb plus the
      monitor latency) with the 0.4 s kept for the 15 mm/s cases (commit 66e3fa3); the time bound is still explored,
      on the scope of those cases (15 mm/s, +/-20 kN).
depends_on: [monitor.jam_speed_threshold, monitor.jam_time_threshold, monitor.jam_angle_threshold, load_path.b_tb, load_path.b_pb]
reviewed: a44b414e53255795
exploration:
  strategy: fault
  duration_s: 5
  load_N: [-20000, 20000]
  speed_mm_s: [5, 15]
  faults: [external_jam]
  fault_time_s: [1.5, 3.5]
  examples: {ci: 40, deep: 2000}
