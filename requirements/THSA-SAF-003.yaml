id: THSA-SAF-003
title: Irreversibility under limit load
text: >-
  With the motor unpowered and both power-off brakes released, the no-back shall hold the surface
  against any constant load up to limit load (40 kN), tensile or compressive, reached without
  reversing through zero, with a surface displacement of at most 10 um over the hold, the hold starting
  0.5 s after the load has reached its value. The lost motion at a reversal of the load through zero is
  bounded by THSA-SAF-013.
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
  it is free play, judged by THSA-SAF-013, not back-driving (see the scope decision).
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
depends_on: [noback.clearance, noback.T_rw]   # the rationale quotes them (the take-up at a reversal)
reviewed: "af319b105c7bd471"
exploration:
  strategy: hold
  load_reversals: false   # a reversal through zero before the hold is THSA-SAF-013's scope (scope decision above)
  duration_s: [3, 5]
  load_N: [-40000, 40000]
  load_rate_N_s: 80000
  tolerances:
    noback.mu_s: [-20%, +20%]
    noback.mu_c: [-20%, +20%]
    noback.F_p: [-20%, +20%]
    screw.f_c: [-50%, +20%]
  examples: {ci: 30, deep: 2000}
