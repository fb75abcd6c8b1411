id: track-down-compression
title: Steady trim down at 15 mm/s under a constant compression load of 20 kN (opposing)
description: >-
  Trapezoidal command of -15 mm/s (26 mm/s^2 ramps, within the EMCU trim-acceleration limit the requirement is stated for) under a constant compression load of 20 kN:
  the opposing quadrant of Fig. 5, for speed tracking per quadrant and the absence of false alarms.
kind: simulation
source: paper section 3.3.1 quadrants (Fig. 5); load level assumed (69 % of the 29 kN test load)
config: full
duration_s: 6.0
command: {shape: trapezoid, amplitude: -15.0, accel: 26.0, start_s: 0.5, hold_s: 4.0}
load: {shape: constant, value: -20000.0}
faults: []
verifies: [THSA-FUN-001, THSA-PER-001, THSA-SAF-004]
