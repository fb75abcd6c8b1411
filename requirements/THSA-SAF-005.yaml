id: THSA-SAF-005
title: Torque limiter protects the motor and the drive train during a jam
text: >-
  During a jam the gearbox torque limiter shall limit the torque of the ball contacts on the screw
  (the thread load of the ball screw, whose thrust the load path carries) to at most 211.2 N*m, and
  the motor electromagnetic torque shall stay at most 6.27 N*m.
rationale: >-
  The torque limiter slip torque is 192 N*m +/-3 % at the gearbox output (parameter file T_tl, assumed:
  a design decision of THSA-SAF-004, above the largest normal-operation breakaway, below the motor's
  current-limited output of about 234 N*m); 211.2 N*m is the setting plus 10 % for the setting
  tolerance and the static-to-dynamic friction spread of a friction limiter (203.5 N*m while the
  setting was 185 N*m). If T_tl is re-set, this threshold follows it. The limiter's own
  output is clipped at its setting by construction (a massless hub slipping at T_tl), so judging it
  would be a tautology; the ball torque is what the limiter protects: it is the limiter output less the
  screw-nut friction and the no-back disks' drag, plus what the screw's inertia (downstream of the
  limiter) adds when the nut is stopped, and it varies with the jam's quadrant and load (167.4-169.5 N*m on
  the external-jam cases of the shipped model). The motor torque
  bound is the current-limited torque k_t * I_max = 0.38 * 15 = 5.7 N*m plus 10 %, the rated peak the
  motor and its bearings are qualified for: a jam must not drive the motor beyond it.
type: safety
level: subsystem
method: test
source: paper section 2 (gearbox torque limiter), section 5.3 (Fig. 16)
parents:
  - THSA-SAF-001
criteria:
  - metric: peak_ball_torque_Nm
    op: "<="
    threshold: 211.2
    unit: N*m
  - metric: peak_motor_torque_Nm
    op: "<="
    threshold: 6.27
    unit: N*m
verified_by:
  - paper-5.3-jam
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
  - internal-jam-screw-nut
depends_on: [gearbox.T_tl, motor.k_t, motor.I_max]
reviewed: "cf69a703e8d7235d"
