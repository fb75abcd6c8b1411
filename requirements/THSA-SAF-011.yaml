id: THSA-SAF-011
title: External jam detected and surface frozen
text: >-
  When the control surface is locked by an external jam in any operating quadrant, the EMCU jam
  monitor shall detect it within 0.4 s of the jam and the THSA shall hold the surface frozen with a
  post-freeze surface motion of at most 0.1 mm.
rationale: >-
  With the nut locked, the screw first keeps turning and walks axially through the compliant load
  path (eq. 7: up to 2 x b_pb of backlash on the disk springs, then the no-back contact stiffness)
  until its thrust reaches the torque-limiter setting; only then does the limiter slip and the
  RVDT / motor-speed discrepancy appear. At 15 mm/s that walk takes up to (2 b_pb + 2.3 mm) / 15 mm/s
  ~ 0.25 s; the monitor then needs 10 r/min held for 0.02 s behind a 5 ms filter (parameter file,
  assumed). 0.4 s bounds the worst quadrant (0.31 s on the shipped model) with margin. The monitor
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
  - metric: detection_time_s
    op: "<="
    threshold: 0.4
    unit: s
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
reviewed: 54058c06402f2cdf
exploration:
  strategy: fault
  duration_s: 5
  load_N: [-20000, 20000]
  speed_mm_s: [5, 15]
  faults: [external_jam]
  fault_time_s: [1.5, 3.5]
  examples: {ci: 40, deep: 2000}
