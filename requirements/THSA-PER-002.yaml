id: THSA-PER-002
title: Speed-loop stability margins
text: >-
  The linearised trim speed loop (motor, current loop, speed controller with its gains as loaded,
  gear mesh, screw, screw-nut and load-path compliances with the THS mass) shall have a phase margin
  of at least 45 deg and a gain margin of at least 6 dB.
rationale: >-
  45 deg and 6 dB are the customary minimum stability margins for flight control actuation loops
  (the classical SAE AS94900 / MIL-F-9490D values for single-loop margins); they keep the overshoot of
  the speed response near 20 % and leave room for the gain variation of the no-back friction and the
  load-path compliance. Computed with python-control (analysis), since margins are not observable from
  a time-domain run. The PI is designed on a rigid plant (all inertias reflected to the motor,
  model/control_design.py) for a 60 deg target, so the margins on that plant are the design target
  read back: they are reported as design values (design_phase_margin_deg 60.0, design_gain_margin_db
  36.7), not evidence. The evidence is the loop with the gains frozen as designed on the shipped
  parameters, evaluated on an independent plant that adds the gear mesh (k_g, d_g), the screw-nut
  contact (k_sn, d_sn) and the disk springs (2 k_ds, 2 d_ds, the axial mode of the THS mass at 14.4 Hz):
  60.0 deg and 36.2 dB at 114.7 rad/s on the shipped model. The compliances barely move them (the THS
  mass reaches the motor through (l/2 pi)^2 / i^2), but a plant that differs from the one designed for
  does: motor inertia x10 gives 23.5 deg, k_t at 0.1 N*m/A 37.5 deg, the EMCU period x5 23.5 dB, the
  speed gains at a third 41.1 deg.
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
reviewed: "4d83b6c3435dd812"
