id: hold-tension-limit-load
title: Irreversibility under tension limit load, motor unpowered, brakes released
description: >-
  The load rises to the tension limit load of 40 kN in 0.5 s and is held 10.5 s with the motor
  unpowered (inverter off) and both power-off brakes released, so only the no-back holds the
  surface. The first pawl clearance is taken up while the load rises and the no-back locks within 0.2 s of the load arriving; the drift window starts at 1 s, 0.5 s after the load has reached its value (THSA-SAF-003's text).
kind: simulation
source: paper section 3.3 (irreversibility), Fig. 7 (a); limit load assumed at 40 kN (1.38 x the 29 kN test load)
config: full
duration_s: 11.0
drive: "off"
brakes: released
command: {shape: constant, value: 0.0}
load: {shape: ramp, from: 0.0, to: 40000.0, start_s: 0.0, end_s: 0.5}
hold_window_s: [1.0, 11.0]
faults: []
verifies: [THSA-SAF-003]
