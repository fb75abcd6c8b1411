id: found-thsa-saf-001-91bd4005
title: 'Regression: counterexample to THSA-SAF-001 found by verify explore (bench profile)'
description: >-
  Broke THSA-SAF-001's former 0.45 s deadline at every speed: the jam at 2.1 s during a -10 mm/s trim against +20 kN is
  detected after 0.437 s (4.28 mm of screw travel) and both brakes engage at 0.4575 s (4.32 mm), failing sub-formula
  `brakes_both` at t = 2.55 s. Within THSA-SAF-011's scope (5.5 mm of travel; 0.4 s at 15 mm/s only), so it is the scope
  decision's counterexample: THSA-SAF-001 now bounds the travel at every speed and judges this case on it. Replay:
  verify simulate --case FILE.
kind: simulation
source: verify explore, fault strategy of THSA-SAF-001 (bench_falsify.py:BENCH_DOMAINS[THSA-SAF-001])
config: full
duration_s: 5.0
command: {shape: trapezoid, amplitude: -10.0, accel: 27.7, start_s: 0.2, hold_s: 5.0}
load: {shape: constant, value: 20000.0}
faults:
- {kind: external_jam, time_s: 2.1}
seed: 2001
generated_by:
  tool: verify explore
  hypothesis: 6.173.2
  requirement: THSA-SAF-001
  profile: bench
  sampler: guided
  examples: 28
  config: full
  config_fingerprint: d53e735c9111c088
  base_config_fingerprint: d53e735c9111c088
  model_sets: []
  tolerances: {}
  domain_fingerprint: 03caec8951a5c200
  margin: -1.0
  worst_margin: -1.0
verifies: [THSA-SAF-001]
