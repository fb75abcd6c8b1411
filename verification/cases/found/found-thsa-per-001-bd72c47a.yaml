id: found-thsa-per-001-bd72c47a
title: Counterexample to THSA-PER-001 found by verify explore (ci profile)
description: 'Shrunk scenario that breaks THSA-PER-001: E_vmax_pct = 40.0093 %, required <= 40. Normalised margin
  -0.00023235; the worst margin seen in the search was -0.158958. Replay: verify simulate --case FILE.'
kind: simulation
source: verify explore, tracking strategy of THSA-PER-001 (THSA-PER-001.yaml)
config: full
duration_s: 6.0
command: {shape: triangle, amplitude: 10.0, period_s: 1.34, start_s: 1.0}
load: {shape: constant, value: 14070.0}
faults: []
seed: 0
generated_by:
  tool: verify explore
  hypothesis: 6.170.29
  requirement: THSA-PER-001
  profile: ci
  sampler: hypothesis
  examples: 60
  config: full
  config_fingerprint: e0d8b1bc11ecf1e1
  base_config_fingerprint: e0d8b1bc11ecf1e1
  model_sets: []
  tolerances: {}
  domain_fingerprint: c8a508e433d3fa07
  margin: -0.000232
  worst_margin: -0.158958
verifies: []
