id: found-thsa-saf-011-5953e554
title: Counterexample to THSA-SAF-011 found by verify explore (ci profile)
description: 'Shrunk scenario that breaks THSA-SAF-011: detection_time_s = 0.5696 s, required <= 0.4. Normalised
  margin -0.424; the worst margin seen in the search was -1.0655. Replay: verify simulate --case FILE.'
kind: simulation
source: verify explore, fault strategy of THSA-SAF-011 (THSA-SAF-011.yaml)
config: full
duration_s: 5.0
command: {shape: trapezoid, amplitude: 5.0, accel: 17.0, start_s: 1.0, hold_s: 5.0}
load: {shape: constant, value: 0.0}
faults:
- {kind: external_jam, time_s: 2.0}
seed: 0
generated_by:
  tool: verify explore
  hypothesis: 6.170.29
  requirement: THSA-SAF-011
  profile: ci
  sampler: hypothesis
  examples: 40
  config: full
  config_fingerprint: e0d8b1bc11ecf1e1
  base_config_fingerprint: e0d8b1bc11ecf1e1
  model_sets: []
  tolerances: {}
  domain_fingerprint: e6f1e2c538c7d7f5
  margin: -0.424
  worst_margin: -1.0655
verifies: []
