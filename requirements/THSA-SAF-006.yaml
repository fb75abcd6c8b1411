id: THSA-SAF-006
title: Both power-off brakes engage together
text: >-
  When either channel commands the power-off brakes, the primary and the backup POB shall both
  engage within 1 ms of each other, with both brakes' engagement-time tolerances.
rationale: >-
  One POB alone holds the torque-summed drive but leaves the other motor free to be back-driven
  through the summing gear; the fail-frozen and load-path-failure responses assume both brakes. 1 ms
  is an order of magnitude below the mechanical engagement time of a POB (tens of ms), so the two
  brakes act as one. The channel that detects drops its own POB at once; the other channel drops its
  POB when the detection reaches it over the cross-channel data link, at the next CCDL frame
  (control.ccdl_period, 0.5 ms), so the simulated skew depends on when the detection falls in the frame
  (0.2-0.5 ms on the shipped cases). The worst case adds each brake's engagement-time spread
  (brake.t_engage_tol, +/-0.2 ms each).
type: safety
level: subsystem
method: test
source: paper section 2 (motor and brake assemblies), section 3.4
parents:
  - THSA-SAF-001
  - THSA-SAF-002
criteria:
  - metric: brake_engage_skew_worst_s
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
depends_on: [brake.t_engage, brake.t_engage_backup, brake.t_engage_tol, control.ccdl_period]
reviewed: "5ef9d14260bdcb87"
