id: analysis-speed-loop-margins
title: Stability margins of the linearised speed loop (python-control)
description: >-
  Gain and phase margins of the EMCU speed loop on the linearised drive (inertias reflected to the
  motor, current loop closed, 1.5 sample delay), computed with control.margin.
kind: analysis
analysis: speed_loop_margins
source: model/control_design.py
config: full
verifies: [THSA-PER-002]
