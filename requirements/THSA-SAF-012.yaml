id: THSA-SAF-012
title: Internal jam detected and surface frozen
text: >-
  When the drive train jams internally (screw-nut friction rising above what the motor can
  overcome), the EMCU jam monitor shall detect it within 0.2 s and the THSA shall hold the surface
  frozen with a post-freeze surface motion of at most 0.1 mm.
rationale: >-
  Same monitor and same hold limit as the external jam (THSA-SAF-011): the jam monitor sees the
  RVDT/motor speed discrepancy whatever stops the screw. The internal jam is a separate item because
  its failure mechanism (friction step at the screw-nut, section 3.4) and its injection are different,
  and because the surface is not held by the jam itself: only the brakes and the no-back hold it.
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
  - metric: monitor
    op: "=="
    threshold: jam
  - metric: detection_time_s
    op: "<="
    threshold: 0.2
    unit: s
  - metric: frozen
    op: "=="
    threshold: true
  - metric: post_freeze_drift_mm
    op: "<="
    threshold: 0.1
    unit: mm
verified_by:
  - internal-jam-screw-nut
reviewed: 584ba53004a89e3d
