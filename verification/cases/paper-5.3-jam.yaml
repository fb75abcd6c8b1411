id: paper-5.3-jam
title: Jamming fault - control surface locked by a mechanical stop at 3.5 s (paper section 5.3, Fig. 16)
description: >-
  Trim down at 15 mm/s under a 15 kN tensile load; at 3.5 s the surface is locked by a stop. The
  motor torque rises, the torque limiter slips, RVDT and motor speeds desynchronise, the jam monitor
  detects and both POBs engage: both channels fail/frozen.
kind: simulation
source: paper section 5.3 (1), Fig. 16; command and load assumed (the paper shows them only in the figure)
config: full
duration_s: 6.0
command: {shape: trapezoid, amplitude: -15.0, accel: 30.0, start_s: 1.0}
load: {shape: constant, value: 15000.0}
faults:
  - {kind: external_jam, time_s: 3.5}
verifies: [THSA-FUN-001, THSA-SAF-001, THSA-SAF-005, THSA-SAF-006, THSA-SAF-011]
