id: THSA-SAF-001
title: Fail-frozen on jamming
text: >-
  The THSA shall detect a jam of the control surface or of its own drive train and shall hold the
  surface fail-frozen (both power-off brakes engaged, both channels in fail/frozen state).
rationale: >-
  A jam that is not detected leaves the drive fighting the jam (motor at the current limit, torque
  limiter slipping) and the surface position uncontrolled once the jam clears; a THSA runaway is
  catastrophic, so the accepted safe state is fail-frozen. Verified through its children: external
  jam (surface locked by a stop) and internal jam (screw-nut friction step), the torque limiter
  protecting the motor during the jam, and both brakes engaging together.
type: safety
level: system
method: test
source: paper section 3.4 and section 5.3 (Fig. 16)
criteria:
  # Temporal form of the fail-frozen state (issue 15): within 0.45 s of the jam (the 0.4 s detection
  # bound of THSA-SAF-011 plus the 20 ms POB response, brake.t_engage) both brakes are engaged and stay
  # engaged to the end of the run, and the surface does not move more than the 0.1 mm hold limit.
  - name: fail-frozen-after-jam
    stl: >-
      always(rise(jam) implies eventually[0:0.45](always(brakes_both and abs(drift) <= 0.1)))
    signals:
      jam: fault_active
      brakes_both: brakes_both
      drift: {channel: freeze_drift_mm, unit: mm, scale: 0.1}
verified_by:
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
  - paper-5.3-jam
  - internal-jam-screw-nut
reviewed: e80552988f14f05b
