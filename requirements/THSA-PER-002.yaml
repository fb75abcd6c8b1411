id: THSA-PER-002
title: Speed-loop stability margins
text: >-
  The linearised trim speed loop (motor, current loop, speed controller, gearbox and screw
  inertia) shall have a phase margin of at least 45 deg and a gain margin of at least 6 dB.
rationale: >-
  45 deg and 6 dB are the customary minimum stability margins for flight control actuation loops
  (the classical SAE AS94900 / MIL-F-9490D values for single-loop margins); they keep the overshoot of
  the speed response near 20 % and leave room for the gain variation of the no-back friction and the
  load-path compliance that the linear model leaves out. Computed with python-control on the
  linearised loop (analysis), since margins are not observable from a time-domain run.
type: performance
level: subsystem
method: analysis
source: paper section 2 (EMCU speed loop); loop gains assumed in the parameter file
parents:
  - THSA-PER-001
criteria:
  - metric: phase_margin_deg
    op: ">="
    threshold: 45.0
    unit: deg
  - metric: gain_margin_db
    op: ">="
    threshold: 6.0
    unit: dB
verified_by:
  - analysis-speed-loop-margins
reviewed: 7c4e6da4dcb3b7c0
