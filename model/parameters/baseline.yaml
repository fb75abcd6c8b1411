# THSA model configuration `baseline`: the paper's parameters with every nonlinear effect switched off
# (ideal load-path stiffness, no pawl clearance, Coulomb no-back friction, no gear backlash,
# frictionless screw-nut, no motor viscous friction). The starting point of diagnosis.
name: baseline
inherits: full
description: Linearised mechanics; the candidate effects of diagnosis are all off.
effects:
  load_path_backlash: false
  noback_rotary_backlash: false
  noback_stribeck: false
  gear_backlash: false
  screw_nut_friction: false
  motor_viscous_friction: false
