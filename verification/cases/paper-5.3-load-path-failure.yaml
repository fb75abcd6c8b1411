id: paper-5.3-load-path-failure
title: Primary load path failure - backlash inserted at the upper gimbal at 7.5 s (paper section 5.3, Fig. 17)
description: >-
  Trim up at 15 mm/s against a 29 kN tensile load; at 7.5 s a 10 mm backlash is inserted between
  the upper gimbal and the airframe (primary path disconnected). The tie-bar clearance closes and
  the secondary path carries the load; the LVDT monitor detects and the POBs freeze the surface.
kind: simulation
source: paper section 5.3 (2), Fig. 17; command and load assumed
config: full
duration_s: 9.0
command: {shape: trapezoid, amplitude: 15.0, accel: 30.0, start_s: 1.0}
load: {shape: constant, value: 29000.0}
faults:
  - {kind: load_path_failure, time_s: 7.5, backlash_mm: 10.0}
verifies: [THSA-SAF-002, THSA-SAF-006]
