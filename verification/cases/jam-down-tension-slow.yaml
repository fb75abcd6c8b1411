id: jam-down-tension-slow
title: External jam while trimming down at 5 mm/s under the 29 kN limit tension (aiding)
description: >-
  The surface is locked by a mechanical stop at 3 s while the actuator trims down at 5 mm/s (the
  slow end of THSA-SAF-011's exploration domain) under the 29 kN limit tension. Slow is the hard
  case for the monitors' attribution: the screw walks through the compliant primary path slowly, so
  the LVDT sees the jam thrust's deflection for longest (~0.1 s) before the limiter slips and the
  jam monitor decides; the down direction loads the softer upper no-back contact (k_p_u) and the
  limit load gives the longest walk (the most screw travel before detection).
kind: simulation
source: issue 11 (torque-limiter and tie-bar budget of THSA-SAF-004 / THSA-SAF-011); quadrant, speed and load assumed
config: full
duration_s: 5.0
command: {shape: trapezoid, amplitude: -5.0, accel: 30.0, start_s: 0.5}
load: {shape: constant, value: 29000.0}
faults:
  - {kind: external_jam, time_s: 3.0}
verifies: [THSA-SAF-011]
