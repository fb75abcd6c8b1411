id: analysis-speed-loop-margins
title: Stability margins of the linearised speed loop (python-control)
description: >-
  Gain and phase margins of the EMCU speed loop with the PI gains frozen as designed on the shipped
  parameters, on the linearised compliant drive (gear mesh, screw-nut contact, disk springs and THS
  mass; current loop closed, 1.5 sample delay), computed with control.stability_margins; the rigid
  design plant's margins are reported beside them as design values (design_*), not evidence.
kind: analysis
analysis: speed_loop_margins
source: model/control_design.py
config: full
verifies: [THSA-PER-002]
