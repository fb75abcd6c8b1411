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
mutation_justification: >-
  No single catalogued design fault drives the phase current past 15.75 A, because in this design the torque
  limiter (192 N*m +/-3 %) slips below the motor's current-limited output (eta i k_t I_max = 234 N*m): in a jam the
  limiter slips with the motor at about 13.6 A, so the current limit is a backstop no scenario reaches. The
  metric is not constant: the limiter set 30 % high brings the jam peak to 15.2 A (margin +0.037), a 40 % lower
  limit caps it at 9 A. A fault of the current loop itself (sensor gain) would be the mutant that kills it; the
  model has no current-sensor error yet.
depends_on: [motor.I_max, gearbox.T_tl]
reviewed: "08948207bf9f3f2f"
