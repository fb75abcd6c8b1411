id: found-thsa-saf-003-e5e68813
title: Counterexample to THSA-SAF-003 found by verify explore (ci profile settings, 300 examples, seed 5)
description: 'Shrunk scenario that breaks THSA-SAF-003: max_hold_drift_um = 11.39 um, required <= 10; stl:no-back-holds:
  violated at t = 3.0000 s (robustness -0.139): abs(hold_drift_um) <= 10.0 -- failing sub-formula `abs(hold_drift_um)
  <= 10.0` at t = 3.0000 s. Normalised margin -0.138999; the worst margin seen in the search was -17.7153. Replay:
  verify simulate --case FILE.'
kind: simulation
source: verify explore, hold strategy of THSA-SAF-003 (THSA-SAF-003.yaml)
config: full
duration_s: 3.0
drive: 'off'
brakes: released
command: {shape: constant, value: 0.0}
load:
  shape: points
  points:
  - [0.0, 0.0]
  - [0.0, 0.0]
  - [0.07, -550.0]
hold_window_s: [0.57, 3.0]
faults: []
sets: {noback.mu_s: 0.007, noback.mu_c: 0.0045, noback.F_p: 500.0, screw.f_c: 0.007}
seed: 5
generated_by:
  tool: verify explore
  hypothesis: 6.177.3
  requirement: THSA-SAF-003
  profile: ci
  sampler: hypothesis
  examples: 300
  config: full
  config_fingerprint: be2e620e36321dcf
  base_config_fingerprint: be2e620e36321dcf
  model_sets: []
  tolerances: {noback.mu_s: 0.007, noback.mu_c: 0.0045, noback.F_p: 500.0, screw.f_c: 0.007}
  domain_fingerprint: 3e0b924bae30c030
  margin: -0.138999
  worst_margin: -17.715342
verifies: []
