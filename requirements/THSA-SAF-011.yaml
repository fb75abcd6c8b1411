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
  ~ 0.25 s. The jam monitor has two criteria on the RVDT and motor sensors; on every case of this item
  the position criterion (2 deg of motor / RVDT angle discrepancy, monitor.jam_angle_threshold) is the
  one that detects, 12.8 ms before the speed criterion (10 r/min held for 0.02 s behind a 5 ms filter)
  would (worst case jam-down-tension: 0.2985 s by position, 0.3113 s by speed alone, measured with the
  position criterion set out of reach; internal jam 0.0047 s vs 0.0210 s), so the speed persistence
  never decides here (the jam-persistence-x10 mutant changes no figure) and the 0.4 s bound is not a
  bound on the monitor's latency, which is 5 to 25 ms of it: the mutant that removes both criteria
  (jam-monitor-inhibited) is what fails it. The walk ends when the thrust through the primary path reaches what the limiter lets
  through: 2 b_pb of backlash plus the path's deflection at that thrust, 4.2-4.4 mm on the shipped
  cases and at most 5.12 mm at the limiter's +3 % with the load-path tolerances at their soft corner
  (k_p -15 %, b_pb 0.85 mm; jam-down-tension-slow, 5 mm/s, 29 kN); 5.5 mm bounds that with the
  monitor latency. The tie-bar clearance b_tb = 3.2 mm (a design decision of THSA-SAF-004; Table 2:
  2.5 mm) stays open through the walk (2.73 mm worst deflection), so the secondary path never
  carries jam thrust and the load-path monitor (2.9 mm) never sees it; with Table 2's 2.5 mm and
  2.3 mm the soft corner closed the tie bar and, at 5 mm/s, the load-path monitor declared the jam. The bound is a travel, not a time, because the walk takes longer the slower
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
  - jam-down-tension-slow
scope_decision:
  - counterexample: verification/cases/found/found-thsa-saf-011-5953e554.yaml
    old: "... the EMCU jam monitor shall detect it within 0.4 s of the jam ..."
    new: "... shall detect it before the screw has travelled 5.5 mm (nut-equivalent) beyond the jam, and within 0.4 s at the 15 mm/s trim speed ..."
    reason: >-
      Exploration found a jam at 5 mm/s detected after 0.57 s: the screw must walk through the compliant load path
      before the limiter slips, which takes longer the slower the trim, so the bound became a travel (2 b_tb plus the
      monitor latency) with the 0.4 s kept for the 15 mm/s cases (commit 66e3fa3); the time bound is still explored,
      on the scope of those cases (15 mm/s, +/-20 kN).
depends_on: [monitor.jam_speed_threshold, monitor.jam_time_threshold, monitor.jam_angle_threshold, monitor.lvdt_threshold, monitor.lvdt_time_threshold, gearbox.T_tl, load_path.b_tb, load_path.b_pb]
reviewed: "34a508658183a096"
exploration:
  strategy: fault
  duration_s: 5
  load_N: [-20000, 20000]
  speed_mm_s: [5, 15]
  faults: [external_jam]
  fault_time_s: [1.5, 3.5]
  examples: {ci: 40, deep: 2000}
