id: paper-5.2-triangular-speed
title: Triangular trim speed command under constant tensile load (paper section 5.2)
description: >-
  Triangular trim speed command, amplitude 15 mm/s, period 24 s, from 0.5 s, under a constant
  29 kN tensile load: trim up is opposing, trim down aiding; the lower ratchet switches at the
  reversal after taking up the pawl clearance. Reference: Table 4.
kind: simulation
source: paper section 5.2, Fig. 15, Table 4
config: full
duration_s: 24.5
command: {shape: triangle, amplitude: 15.0, period_s: 24.0, start_s: 0.5}
load: {shape: constant, value: 29000.0}
faults: []
verifies: [THSA-FUN-001, THSA-PER-001, THSA-SAF-004]
