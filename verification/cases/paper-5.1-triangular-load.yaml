id: paper-5.1-triangular-load
title: Trapezoidal trim-down command under a triangular aerodynamic load (paper section 5.1)
description: >-
  Negative trapezoidal trim speed command, amplitude 15 mm/s and acceleration 30 mm/s^2 from 1 s,
  against a triangular load demand of amplitude 29 kN and period 15 s starting with the command.
  The load is aiding while tensile and opposing while compressive; both no-back sides and the
  load-path backlash region are crossed. Reference: Table 3.
kind: simulation
source: paper section 5.1, Fig. 14, Table 3
config: full
duration_s: 15.0
command: {shape: trapezoid, amplitude: -15.0, accel: 30.0, start_s: 1.0, hold_s: 12.5}
# delay_s: the rig's realised force lags its demand ("the realized force is not the exact triangle
# demand because of the bounded dynamic performance of the load generator"); 0.75 s reproduces the
# t_bf,l of Table 3 (assumed, see tools/calibrate.py). A stand-in with no physical basis of its own: the
# tolerance campaign draws it uniform [0, 1.5] s (verification/campaigns/tolerances.yaml), so no verdict rests on it.
load: {shape: triangle, amplitude: 29000.0, period_s: 15.0, start_s: 1.0, delay_s: 0.75}
calibrated:
  load.delay_s: {unit: s, against: "Table 3 full-model row, t_bf,l (9.36 s)", method: "one-at-a-time sweep over 0, 0.5, 0.75, 1.0 s (tools/calibrate.py delay)", uncertainty: {range: "0 to 1.5 s", basis: "the tolerance campaign draws it uniform over that range, so no verdict rests on 0.75 s"}}
faults: []
verifies: [THSA-FUN-001, THSA-PER-001, THSA-SAF-004]
