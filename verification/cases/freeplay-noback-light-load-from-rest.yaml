id: freeplay-noback-light-load-from-rest
title: Lost motion as a light load is applied to the unloaded actuator, no-back alone (THSA-SAF-003's second counterexample)
description: >-
  The shrunk scenario with which a 300-example exploration of THSA-SAF-003 (seed 5) moved the surface
  11.4 um over its drift window (and 187 um in the worst scenario it saw): motor unpowered, both brakes
  released, the unloaded actuator receives 550 N of compression in 0.07 s. At zero load neither pawl
  holds the screw (both sit inside their circumferential clearance, up to 6.1 deg); at 550 N the
  back-driving torque (1.05 N*m) barely exceeds the freewheel friction of the two ratchets the screw
  drags (2 T_rw = 1.0 N*m), so the screw turns at 0.0235 rpm through the clearance and the take-up lasts
  43 s, then stops for good when the pawl blocks: 0.203 mm of nut travel by screw rotation (6.1 deg of the
  12 mm lead), lost motion (THSA-SAF-013), not back-driving (THSA-SAF-003). Below about 0.52 kN the torque
  does not overcome the freewheel friction (no motion); from about 3 kN the take-up ends within 0.5 s of
  the load's arrival. The creep speed, hence the 43 s, is set by the screw-nut friction's regularisation
  (screw.v_slide, assumed): the duration is the model's, the clearance-bounded 0.203 mm is not. 120 s, so
  that a screw that did not stop could not pass: at the take-up's speed it would turn 0.56 mm by the end
  (pawl-clearance-x3, 18.3 deg: 0.562 mm, against 0.281 mm in a 60 s run).
kind: simulation
source: THSA-SAF-003 exploration (verify explore --examples 300 --seed 5, session 19); paper section 3.3.2 (pawl clearance)
config: full
duration_s: 120.0
drive: "off"
brakes: released
command: {shape: constant, value: 0.0}
load: {shape: points, points: [[0.0, 0.0], [0.07, -550.0]]}
faults: []
verifies: [THSA-SAF-013]
