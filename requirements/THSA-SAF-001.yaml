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
reviewed: 1aee9fad2d8a5303
