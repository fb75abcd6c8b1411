id: THSA-FUN-001
title: Motor phase current stays within the drive current limit
text: >-
  The motor control electronics shall limit the primary motor phase current to the configured
  current limit I_max = 15 A in every operating quadrant, during nominal trimming and while a jam
  or a load path failure is being detected.
rationale: >-
  I_max = 15 A (Table 2) sizes the power stage, the motor winding temperature rise and the DC bus
  budget. The threshold is I_max plus 5 % (15.75 A) to allow for the current-loop overshoot of a
  PI loop with a 15 A saturation and for the measurement accuracy of a shunt-based phase current
  sensor (typically 2-3 % of full scale). Jam cases are included because a stalled drive train is
  the worst case for the current loop: the speed loop saturates its demand at I_max.
type: function
level: subsystem
method: test
source: paper section 2 (MCE) and Table 2 (I_max)
criteria:
  - metric: peak_motor_current_A
    op: "<="
    threshold: 15.75
    unit: A
verified_by:
  - paper-5.1-triangular-load
  - paper-5.2-triangular-speed
  - track-up-tension
  - track-down-tension
  - track-up-compression
  - track-down-compression
  - paper-5.3-jam
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
  - internal-jam-screw-nut
reviewed: e872a2dd674bc2c4
