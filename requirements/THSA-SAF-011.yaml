id: THSA-SAF-011
title: External jam detected and surface frozen
text: >-
  When the control surface is locked by an external jam in any operating quadrant, the EMCU jam
  monitor shall detect it within 0.2 s of the jam and the THSA shall hold the surface frozen with a
  post-freeze surface motion of at most 0.1 mm.
rationale: >-
  The jam monitor fires when |RVDT speed - motor speed / i| exceeds 20 r/min for 0.05 s (parameter
  file, assumed). After an external jam the discrepancy builds within a few tens of milliseconds as
  the torque limiter slips, so detection follows in about 0.05-0.1 s; 0.2 s is twice that, with
  margin for the slower build-up at low speed. 0.1 mm at the nut is below the position resolution the
  FCC trims with and is the fail-frozen hold limit of issue 4.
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
  - paper-5.3-jam
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
reviewed: 3f3b67594674c944
