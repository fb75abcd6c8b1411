id: THSA-SAF-006
title: Both power-off brakes engage together
text: >-
  When either channel commands the power-off brakes, the primary and the backup POB shall both
  engage within 1 ms of each other.
rationale: >-
  One POB alone holds the torque-summed drive but leaves the other motor free to be back-driven
  through the summing gear; the fail-frozen and load-path-failure responses assume both brakes. 1 ms
  is an order of magnitude below the mechanical engagement time of a POB (tens of ms), so the two
  brakes act as one.
type: safety
level: subsystem
method: test
source: paper section 2 (motor and brake assemblies), section 3.4
parents:
  - THSA-SAF-001
  - THSA-SAF-002
criteria:
  - metric: brake_engage_skew_s
    op: "<="
    threshold: 0.001
    unit: s
verified_by:
  - paper-5.3-jam
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
  - internal-jam-screw-nut
  - paper-5.3-load-path-failure
reviewed: 150d207b417bc017
