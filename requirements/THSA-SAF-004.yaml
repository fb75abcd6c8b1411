id: THSA-SAF-004
title: No false fault detection in nominal operation
text: >-
  In nominal operation in every operating quadrant, up to 29 kN, neither the jam monitor nor the
  load path monitor shall detect a fault.
rationale: >-
  A false detection freezes the stabilizer: it is a loss of pitch trim, classified major, and it
  leaves a healthy actuator frozen. The count must be zero; the criterion "fewer than one alarm"
  gives a margin of +1 per case. The monitor thresholds are chosen above the nominal worst signals
  (max_speed_discrepancy_rpm, max_lvdt_variation_mm) reported by the same cases. Under manufacturing
  tolerances (campaign `tolerances`) the no-back's static friction mu_s decides it: above +14 % of
  nominal its breakaway torque at the 29 kN reversal of section 5.2 exceeds the torque limiter setting,
  the limiter slips about 1.7 deg and the jam monitor's position criterion declares a jam (P(violation)
  0.06 with a 20 % 3-sigma lining tolerance). Design decision: the lining is specified to 10 % (3 sigma)
  after a run-in of the disks, which puts +14 % at 4.2 sigma; raising the limiter setting instead would
  let a jam's thrust past the load-path monitor threshold (THSA-SAF-011 requires the jam monitor).
type: safety
level: system
method: test
source: paper section 3.4 (monitoring); section 5.1-5.2 scenarios
criteria:
  - metric: false_alarms
    op: "<"
    threshold: 1
    unit: ""
verified_by:
  - paper-5.1-triangular-load
  - paper-5.2-triangular-speed
  - track-up-tension
  - track-down-tension
  - track-up-compression
  - track-down-compression
reviewed: 698933e8a1fe15ff
exploration:
  strategy: nominal
  duration_s: [5, 10]
  load_N: [-29000, 29000]
  load_rate_N_s: 8000
  command_shapes: [hold, trapezoid, triangle, sine, steps]
  load_shapes: [constant, ramp, triangle, sine, steps]
  examples: {ci: 60, deep: 3000}
