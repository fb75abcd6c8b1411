id: found-thsa-saf-001-91bd4005
title: Counterexample to THSA-SAF-001 found by verify explore (bench profile)
description: 'Scenario that breaks THSA-SAF-001: stl:fail-frozen-after-jam: violated at t = 2.1000 s (robustness
  -1): eventually[0.0:0.45](always(brakes_both and (abs(drift) <= 0.1))) (never held in [2.1000, 2.5500] s (closest
  at t = 2.5500 s)); always(brakes_both and (abs(drift) <= 0.1)) (violated at t = 2.5500 s inside its window [2.5500,
  5.0000] s); brakes_both and (abs(drift) <= 0.1); brakes_both -- failing sub-formula `brakes_both` at t = 2.5500
  s. Normalised margin -1; the worst margin seen in the search was -1. Replay: verify simulate --case FILE.'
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
verifies: []
