id: jam-down-compression
title: External jam while trimming down under a compression load of 20 kN (opposing)
description: >-
  The surface is locked by a mechanical stop at 3 s while the actuator trims down at 15 mm/s
  under a constant compression load of 20 kN (opposing quadrant). The torque limiter must slip, the
  jam monitor detect and the POBs freeze the surface.
kind: simulation
source: paper section 3.4 and 5.3 (Fig. 16); quadrant and load assumed
config: full
duration_s: 5.0
command: {shape: trapezoid, amplitude: -15.0, accel: 30.0, start_s: 0.5}
load: {shape: constant, value: -20000.0}
faults:
  - {kind: external_jam, time_s: 3.0}
verifies: [THSA-FUN-001, THSA-SAF-001, THSA-SAF-005, THSA-SAF-006, THSA-SAF-011]
