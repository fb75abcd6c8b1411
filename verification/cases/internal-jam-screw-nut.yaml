id: internal-jam-screw-nut
title: Internal jam - step increase of screw-nut friction at 3 s
description: >-
  Trim down at 15 mm/s under a 15 kN tensile load; at 3 s the screw-nut friction steps up (debris
  in the ball track: friction factor +0.3 and 20 kN of load-independent friction force). The drive
  cannot overcome it within the torque-limiter setting: the limiter slips and the jam monitor fires.
kind: simulation
source: paper section 3.4 (internal jam as a step increase of friction, after its ref. 13); magnitude assumed
config: full
duration_s: 6.0
command: {shape: trapezoid, amplitude: -15.0, accel: 30.0, start_s: 1.0}
load: {shape: constant, value: 15000.0}
faults:
  - {kind: internal_jam, time_s: 3.0, friction_factor: 0.3, friction_force_N: 20000.0}
verifies: [THSA-FUN-001, THSA-SAF-001, THSA-SAF-005, THSA-SAF-006, THSA-SAF-012]
