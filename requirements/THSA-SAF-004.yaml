id: THSA-SAF-004
title: No false fault detection in nominal operation
text: >-
  In nominal operation in every operating quadrant, up to 29 kN, neither the jam monitor nor the
  load path monitor shall detect a fault.
rationale: >-
  A false detection freezes the stabilizer: it is a loss of pitch trim, classified major, and it
  leaves a healthy actuator frozen. The count must be zero; the criterion "fewer than one alarm"
  gives a margin of +1 per case. The monitor thresholds are chosen above the nominal worst signals
  (max_speed_discrepancy_rpm, max_lvdt_variation_mm) reported by the same cases. Under manufacturing
  tolerances (campaign `tolerances`) the torque budget at the 29 kN reversal of section 5.2 decides it:
  the no-back's breakaway (static friction mu_s) plus the screw-nut friction (f_c, eq. 5) must stay
  under the torque limiter's slip torque T_tl, else the limiter slips and the jam monitor declares a
  jam. Only a limiter within about 3 N*m of the breakaway's transient peak slips a bounded amount
  (0.34 deg at 2.7 N*m under it); further below, the slip is not a bounded event a cleverer jam
  criterion could tolerate: with the position criterion off, a 182 N*m limiter at the round-2 corner
  slips 17.7 deg until the speed criterion fires, because the drive cannot break the no-back loose.
  So the budget must hold with the limiter's own setting tolerance in it. Rounds 1-2 (lining 10 % at 3 sigma; breakaway screened to nominal +7 %,
  +1 % measurement; T_tl exactly 185 N*m) left no room: the screened corner (mu_s +8 %, f_c +20 %)
  needs 185.0 N*m, so a setting 1.6 % low fired the alarm, while the jam side allowed no higher
  setting. Decision (third round, issue 11; dt 5e-5 s figures): (1) the limiter is set on a torque
  bench at acceptance to 192 N*m +/-3 % (186.2-197.8 N*m); (2) every no-back's breakaway torque is
  measured at acceptance after run-in (measurement sigma 0.5 %) and a unit above nominal +5 % is run
  in again or re-disked (about 7 % of units, from 2 % at +7 %): the 5.2 breakaway with f_c +20 % is
  179.7 N*m at +5 % and 182.7 N*m at +6.5 % (the screen plus 3 measurement sigma), 3.5 N*m under the
  limiter's low end; (3) the jam side is re-opened by the tie-bar clearance, load_path.b_tb 3.2 mm
  (Table 2: 2.5 mm) with the load-path monitor threshold at 2.9 mm (was 2.3 mm). (3) is needed on its
  own account: with Table 2's 2.5 mm the primary path's deflection under the thrust of a 185 N*m
  limiter reached 2.61 mm at the load-path tolerances' soft corner (k_p_u, k_p_l -15 %, b_pb 0.85 mm),
  so the tie bar carried jam thrust and at a 5 mm/s trim the load-path monitor declared the jam
  (jam-down-tension-slow, against THSA-SAF-011); with 3.2 mm / 2.9 mm the worst jam deflection at the
  limiter's high end is 2.73 mm and the jam monitor decides, while a primary failure is still detected
  in 0.057 s (THSA-SAF-002). Not chosen: a lower no-back breakaway through the preload (at 29 kN the
  loaded disk carries the whole load, |F_L| > 2 F_p, so F_p does not enter the breakaway) or through
  mu_s itself (Table 2's lining, and irreversibility rests on it); tightening f_c (wear and
  lubrication, it cannot be screened at acceptance); a tighter limiter tolerance (+/-1 % is not a
  friction limiter's). The tolerance campaign draws T_tl over its +/-3 %, the screened mu_s (the
  lining's law times the probability that the measurement accepts the unit) and the gear efficiency,
  and judges THSA-SAF-011 on jam-down-tension and jam-down-tension-slow beside this item.
type: safety
level: system
method: test
source: paper section 3.4 (monitoring); section 5.1-5.2 scenarios
criteria:
  - metric: false_alarms
    op: "<"
    threshold: 1
    unit: ""
verified_by:
  - paper-5.1-triangular-load
  - paper-5.2-triangular-speed
  - track-up-tension
  - track-down-tension
  - track-up-compression
  - track-down-compression
depends_on: [gearbox.T_tl, noback.mu_s, screw.f_c, load_path.b_tb, load_path.k_p_u, load_path.k_p_l, load_path.b_pb, monitor.jam_angle_threshold, monitor.jam_speed_threshold, monitor.lvdt_threshold]
reviewed: "cb6e9f640b55115e"
exploration:
  strategy: nominal
  duration_s: [5, 10]
  load_N: [-29000, 29000]
  load_rate_N_s: 8000
  command_shapes: [hold, trapezoid, triangle, sine, steps]
  load_shapes: [constant, ramp, triangle, sine, steps]
  examples: {ci: 60, deep: 3000}
