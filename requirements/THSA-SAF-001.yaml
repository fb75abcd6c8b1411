id: THSA-SAF-001
title: Fail-frozen on jamming
text: >-
  The THSA shall detect a jam of the control surface or of its own drive train and shall hold the
  surface fail-frozen (both power-off brakes engaged, both channels in fail/frozen state): both brakes
  engaged before the screw has travelled 5.5 mm (nut-equivalent) beyond the jam, within 0.05 s of the
  jam monitor's detection, and within 0.45 s of the jam at the 15 mm/s trim speed, and staying engaged
  with a surface motion of at most 0.1 mm.
rationale: >-
  A jam that is not detected leaves the drive fighting the jam (motor at the current limit, torque
  limiter slipping) and the surface position uncontrolled once the jam clears; a THSA runaway is
  catastrophic, so the accepted safe state is fail-frozen. Verified through its children: external
  jam (surface locked by a stop) and internal jam (screw-nut friction step), the torque limiter
  protecting the motor during the jam, and both brakes engaging together.
type: safety
level: system
method: test
source: paper section 3.4 and section 5.3 (Fig. 16)
criteria:
  # Temporal form of the fail-frozen state (issue 15), with THSA-SAF-011's bounds. The deadline is a travel:
  # from the jam on, the screw travel (nut-equivalent, from the RVDT and the lead) stays within 5.5 mm until
  # both brakes are engaged and from then on stay engaged with the surface within the 0.1 mm hold limit.
  # 5.5 mm is SAF-011's detection bound; the 20 ms POB response (brake.t_engage) after detection adds no
  # travel, since detection comes after the torque limiter slips and the screw has stopped turning (measured on
  # the jam cases: 0.04 to 0.1 mm between detection and both brakes).
  - name: fail-frozen-within-travel
    stl: >-
      always(rise(jam) implies ((travel <= 5.5) until (always(brakes_both and abs(drift) <= 0.1))))
    signals:
      jam: fault_active
      travel: {channel: fault_travel_mm, unit: mm, scale: 5.5}
      drift: {channel: freeze_drift_mm, unit: mm, scale: 0.1}
  # The time bound where SAF-011 states one, on the same cases (15 mm/s): its 0.4 s plus the 20 ms POB
  # response (brake.t_engage) and 30 ms to spare. Once the torque limiter slips the screw stops turning, so the
  # travel bound alone would pass a brake that engages late; the time bound is what catches it.
  - name: fail-frozen-after-jam
    stl: >-
      always(rise(jam) implies eventually[0:0.45](always(brakes_both and abs(drift) <= 0.1)))
    signals:
      jam: fault_active
      brakes_both: brakes_both
      drift: {channel: freeze_drift_mm, unit: mm, scale: 0.1}
    cases: [paper-5.3-jam, jam-up-tension, jam-down-tension, jam-up-compression, jam-down-compression]
  # The time bound that holds at every speed: from the jam monitor's decision to the fail-frozen state. The
  # travel bound cannot see a late brake (the screw has stopped turning when the limiter slips) and the 0.45 s
  # bound is judged only at 15 mm/s, so without this a brake seconds late would pass on every other case.
  # 50 ms = the 20 ms POB response (brake.t_engage, brake.t_engage_backup; assumed) plus 30 ms to spare, the
  # allocation the 0.45 s bound above also makes after SAF-011's 0.4 s.
  - name: fail-frozen-after-detection
    stl: >-
      always(rise(fired) implies eventually[0:0.05](always(brakes_both and abs(drift) <= 0.1)))
    signals:
      fired: jam_monitor_fired
      brakes_both: brakes_both
      drift: {channel: freeze_drift_mm, unit: mm, scale: 0.1}
verified_by:
  - jam-up-tension
  - jam-down-tension
  - jam-up-compression
  - jam-down-compression
  - paper-5.3-jam
  - internal-jam-screw-nut
  - found-thsa-saf-001-91bd4005
scope_decision:
  - counterexample: verification/cases/found/found-thsa-saf-001-91bd4005.yaml
    old: "... hold the surface fail-frozen (both power-off brakes engaged, both channels in fail/frozen state). [criterion: within 0.45 s of any jam both brakes engaged, and staying engaged]"
    new: "... hold the surface fail-frozen (...): both brakes engaged before the screw has travelled 5.5 mm (nut-equivalent) beyond the jam, and within 0.45 s of the jam at the 15 mm/s trim speed, and staying engaged with a surface motion of at most 0.1 mm. [criteria: fail-frozen-within-travel on every case and scenario; fail-frozen-after-jam on the 15 mm/s cases]"
    reason: >-
      The falsification bench (tools/bench_falsify.py, guided sampler, seed 2001, simulation 28) found on the shipped
      model a jam at 2.1 s during a -10 mm/s trim against +20 kN in which both brakes engaged 0.4575 s after the jam:
      the jam monitor fired after 0.437 s, once the screw had walked 4.28 mm through the compliant load path, and the
      brakes followed 20 ms later, at 4.32 mm. That is within THSA-SAF-011's reviewed scope (detection before 5.5 mm of
      travel; 0.4 s only at 15 mm/s): the walk takes longer the slower the trim. The 0.45 s deadline was SAF-011's old
      time bound plus the brake response, applied at every speed, so the parent claimed more than its child; it now
      states SAF-011's bounds, a travel at every speed and the time on the 15 mm/s cases, and runs the counterexample
      as a case (1.18 mm of travel margin).
reviewed: "3bc02dadeb89ead7"
