id: THSA-SAF-003
title: Irreversibility under limit load
text: >-
  With the motor unpowered and both power-off brakes released, the no-back shall hold the surface
  against any constant load from 3 kN up to limit load (40 kN), tensile or compressive, reached without
  reversing through zero, with a surface displacement of at most 10 um over the hold, the hold starting
  0.5 s after the load has reached its value. The lost motion at a reversal of the load through zero,
  and as a lighter load is applied to the unloaded actuator, is bounded by THSA-SAF-013.
rationale: >-
  Irreversibility is the no-back's reason to exist: the screw lead is back-drivable, and an
  unbraked, unpowered actuator must not be back-driven by the aerodynamic load. The take-up as the
  load arrives is not what the 10 um bounds: on the shipped model the nut still moves 19.1 um (tension)
  and 29.4 um (compression) in the first 0.1-0.2 s after the load has reached 40 kN (the screw turning
  until the no-back locks, and the disk springs settling), then less than 0.2 um; so the hold, and the drift
  window of the cases (hold_window_s), starts 0.5 s after the load arrives, and the drift measured over
  it is 0.0 um. What the 10 um bounds is back-driving (stick friction below the screw-lead torque),
  whose drift grows without bound: with the disk friction at 0.25 x the surface creeps 104 um (tension)
  over the 10 s hold, about 10 um/s (mutant noback-disks-glazed), at 0.2 x it runs away (83 mm), and at
  0.28 x and above it holds (0.0 um). Limit load is taken as 40 kN, 1.38 times the 29 kN test load of the paper (the cases state
  the same assumption). The issue-4 test asks for less than 1 um on the shipped model; the requirement states the
  certification limit, not the model's result, so the margin shows how far the design is from it.
  A load that reverses through zero before the hold is another matter: the screw turns through the
  other pawl's circumferential clearance (up to 6.1 deg, 0.20 mm of nut travel) before that pawl
  blocks, and at a light final load the take-up is slow (1.9 N*m of back-driving torque at 1 kN
  against the 0.5 N*m freewheel friction of the ratchet it drags), so it can outlast the settling
  time of the drift window. That motion is bounded by the clearance and stops when the pawl blocks:
  it is free play, judged by THSA-SAF-013, not back-driving (see the scope decision). So is the
  take-up when a light load is applied to the unloaded actuator, where both pawls sit inside their
  clearance: at 0.55-2.5 kN it outlasts the settling time (second scope decision); below about 0.52 kN
  the screw does not turn at all (the two ratchets' freewheel friction holds it), from 3 kN on it ends
  within 0.5 s.
type: safety
level: system
method: test
source: paper section 3.3.1 (no-back working principle, Fig. 7 (a))
criteria:
  - metric: max_hold_drift_um
    op: "<="
    threshold: 10.0
    unit: um
  # Temporal form (issue 15): while the drive is off and both brakes are released, over the hold,
  # the surface never moves more than 10 um from where the hold started.
  - name: no-back-holds
    pattern: invariance
    assume: drive_off and brakes_released and hold_window
    condition: abs(hold_drift_um) <= 10
verified_by:
  - hold-tension-limit-load
  - hold-compression-limit-load
scope_decision:
  - counterexample: verification/cases/found/found-thsa-saf-003-74a8f7c0.yaml
    old: "... against any constant load up to limit load (40 kN), tensile or compressive, with a surface displacement of at most 10 um over the hold. [exploration: load histories of any sign before the hold]"
    new: "... against any constant load up to limit load (40 kN), tensile or compressive, reached without reversing through zero, with a surface displacement of at most 10 um over the hold. The lost motion at a reversal of the load through zero is bounded by THSA-SAF-013. [exploration: load_reversals: false]"
    reason: >-
      Uniform exploration of the item's own domain (tools/bench_falsify.py, SAF-003 task, seeds 2000 and 2004: 2 of 5
      trials) found holds after a load reversing through zero to a light load (+36.04 kN -> -1.06 kN in 0.82 s;
      -37.66 kN -> +1.23 kN) in which the surface moved 131 um after the load had settled. The mechanism is the take-up of
      the pawl clearance of the side that now blocks, slow at a light load, bounded by the clearance (0.21 mm of
      screw rotation in freeplay-noback-slow-take-up) and ending when the pawl blocks: the no-back does hold against the
      reversed load, after a lost motion. The item is about back-driving under a constant load, whose drift grows without
      bound, so the reversal is taken out of its scope and its domain, and bounded where free play is bounded
      (THSA-SAF-013, which runs this counterexample as a case); the domain still draws every sign, level and rate of a
      load history that keeps its sign.
  - counterexample: verification/cases/found/found-thsa-saf-003-e5e68813.yaml
    old: "... against any constant load up to limit load (40 kN), tensile or compressive, reached without reversing through zero, ... The lost motion at a reversal of the load through zero is bounded by THSA-SAF-013. [exploration: any held load of the envelope]"
    new: "... against any constant load from 3 kN up to limit load (40 kN), tensile or compressive, reached without reversing through zero, ... The lost motion at a reversal of the load through zero, and as a lighter load is applied to the unloaded actuator, is bounded by THSA-SAF-013. [exploration: min_abs_load_N: 3000]"
    reason: >-
      A 300-example exploration of the item's own domain (verify explore --examples 300 --seed 5, session 19; the
      ci profile's 30 examples had not reached it) found the unloaded actuator receiving 550 N of compression in
      0.07 s and the surface moving 11.4 um over the drift window (nominal parameters; the worst scenario of the
      search 187 um). The mechanism is the first scope decision's, from rest: at zero load both pawls sit inside
      their circumferential clearance, and at a light load the back-driving torque barely exceeds the freewheel
      friction of the two ratchets the screw drags (1.05 N*m against 2 T_rw = 1.0 N*m at 550 N), so the screw
      turns slowly through the clearance: 0.0235 rpm for 43 s at 550 N, 0.203 mm (6.1 deg of the 12 mm lead),
      then it stops for good when the pawl blocks (freeplay-noback-light-load-from-rest, 120 s, run to its end
      under THSA-SAF-013's 0.30 mm). The creep speed and so the durations and the band's edges below are the
      model's (set by the screw-nut friction's regularisation, screw.v_slide, assumed); the floor is not
      sensitive to it (at 3 kN, worst tolerance corner: under 0.07 um for v_slide x0.1-3, 2.3 um with the
      clearance +1 deg, 1.6 um with T_rw x2). Drift over the window measured from rest, 5 s runs: nominal
      0.0 um at 0.5 kN, 20.8 um at 0.55 kN, 136-138 um at 0.7-1 kN, 71.8 um at 1.5 kN, 0.3 um at 2 kN, 0.0 um from
      3 kN (tension and compression alike); over the 16 corners of the item's tolerance bands at the slowest and
      fastest load rates, worst 59.4 um at 2 kN, 11.5 um at 2.5 kN, 0.13 um at 3 kN, 0.03 um at 3.5 kN. It is
      bounded free play, not the back-driving the item is about (drift that grows without bound), so held loads
      below 3 kN leave its scope and its domain (the held load's magnitude; earlier levels are free), and the
      take-up is bounded where free play is. What is given up: back-driving at held loads below 3 kN, where the
      preload F_p's friction torque (eq. 7) outweighs a back-driving torque that grows with the load, so it is the
      least likely place for it; the mutant noback-disks-glazed still kills the item at 40 kN.
depends_on: [noback.clearance, noback.T_rw]   # the rationale quotes them (the take-up at a reversal)
reviewed: "d229885cd2c09e9d"
exploration:
  strategy: hold
  load_reversals: false   # a reversal through zero before the hold is THSA-SAF-013's scope (scope decision above)
  min_abs_load_N: 3000    # a lighter held load's take-up from rest is THSA-SAF-013's too (second scope decision)
  duration_s: [3, 5]
  load_N: [-40000, 40000]
  load_rate_N_s: 80000
  tolerances:
    noback.mu_s: [-20%, +20%]
    noback.mu_c: [-20%, +20%]
    noback.F_p: [-20%, +20%]
    screw.f_c: [-50%, +20%]
  examples: {ci: 30, deep: 2000}
