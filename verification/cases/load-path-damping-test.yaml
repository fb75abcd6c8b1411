id: load-path-damping-test
title: Damping of the disk-spring stacks, sinusoidal load test at the axial mode
description: >-
  The acceptance test of THSA-PER-003, run on the model: motor unpowered, both power-off brakes
  engaged, a sinusoidal aerodynamic load of +/-500 N at 15 Hz (the THS mass on the two disk-spring
  stacks, eq. 7's 2 k_ds zone, rings at about 15 Hz; 500 N keeps the deflection inside the preload
  zone, |x_st| < F_p / k_ds = 0.33 mm, where both stacks carry the load and the no-back contact
  branch of eq. 7 is open). The equivalent viscous damping of the load path is the energy it
  dissipates per cycle (primary-path force against the screw's axial deflection) over
  pi omega X^2, taken over the whole cycles after three cycles of settling.
kind: simulation
source: paper section 3.2, eq. (7) and Table 2 (k_ds, F_p); section 5.1 (surface speed oscillation on the load-path compliance); test assumed
config: full
duration_s: 1.5
drive: "off"
brakes: engaged
command: {shape: constant, value: 0.0}
load: {shape: sine, amplitude: 500.0, period_s: 0.0667, start_s: 0.2}
faults: []
verifies: [THSA-PER-003]
