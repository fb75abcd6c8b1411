id: THSA-SAF-012
title: Internal jam detected and surface frozen
text: >-
  When the drive train jams internally (screw-nut friction rising above what the motor can
  overcome), the EMCU jam monitor shall detect it within 0.2 s and the THSA shall hold the surface
  frozen with a post-freeze surface motion of at most 0.1 mm; an internal jam too small to be
  detected shall be harmless (no torque-limiter slip, current within I_max, tracking kept).
rationale: >-
  Same monitor and same hold limit as the external jam (THSA-SAF-011): the jam monitor sees the
  RVDT/motor speed discrepancy whatever stops the screw. The internal jam is a separate item because
  its failure mechanism (friction step at the screw-nut, section 3.4) and its injection are different,
  and because the surface is not held by the jam itself: only the brakes and the no-back hold it.
  A friction step below the detection boundary is absorbed by the drive; the magnitude sweep of
  analysis-internal-jam-boundary must find no magnitude that is neither detected nor harmless
  (fewer than one such magnitude, margin +1), which closes the gap between "detected" and "harmless". The
  boundary moves with the torque limiter's setting (gearbox.T_tl, 192 N*m +/-3 %): the sweep finds no
  undetected-harmful magnitude at either end of that tolerance (186.2 N*m: boundary 2109 N; 197.8 N*m:
  2344 N), but at 184.3 N*m, below it, a 1875 N jam starts slipping so late in the 6 s run that its
  extrapolated slip misses the 10 s allowance, so the setting's tolerance is part of this evidence.
type: safety
level: subsystem
method: test
source: "paper section 3.4 (internal jam: step increase of screw-nut friction)"
parents:
  - THSA-SAF-001
criteria:
  - metric: detected
    op: "=="
    threshold: true
    cases: [internal-jam-screw-nut]
  - metric: monitor
    op: "=="
    threshold: jam
    cases: [internal-jam-screw-nut]
  - metric: detection_time_s
    op: "<="
    threshold: 0.2
    unit: s
    cases: [internal-jam-screw-nut]
  - metric: frozen
    op: "=="
    threshold: true
    cases: [internal-jam-screw-nut]
  - metric: post_freeze_drift_mm
    op: "<="
    threshold: 0.1
    unit: mm
    cases: [internal-jam-screw-nut]
  - metric: undetected_harmful_jams
    op: "<"
    threshold: 1
    unit: ""
    cases: [analysis-internal-jam-boundary]
verified_by:
  - internal-jam-screw-nut
  - analysis-internal-jam-boundary
depends_on: [gearbox.T_tl, monitor.jam_angle_threshold]
reviewed: "434c8a8013bdf7c7"
exploration:
  strategy: fault
  duration_s: 5
  load_N: [-20000, 20000]
  speed_mm_s: [5, 15]
  faults: [internal_jam]
  fault_time_s: [1.5, 3.5]
  fault_magnitudes:
    internal_jam: {friction_factor: [0.2, 0.5], friction_force_N: [20000, 40000]}
  criteria: [detected, monitor, detection_time_s, frozen, post_freeze_drift_mm]
  examples: {ci: 40, deep: 2000}
