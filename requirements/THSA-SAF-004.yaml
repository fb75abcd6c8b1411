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
  under the torque limiter setting T_tl = 185 N*m, else the limiter slips about 1.7 deg and the jam
  monitor's position criterion (2 deg) declares a jam. Budget on the shipped model (5.2, dt 5e-5 s):
  with f_c nominal the limiter first slips at mu_s +10 % and the alarm fires from +11 %; with f_c at
  +20 % (its tolerance) it slips from +8 % (0.002 deg) and the alarm fires from +9.3 %. The first
  decision (lining 10 % at 3 sigma, truncated there) left that corner inside the tolerance box: 2/3000
  false alarms, mu_s +9.2-9.7 % with f_c +19.5-20 %. Decision, with f_c in the budget: the breakaway
  torque of every no-back is measured at acceptance after the run-in of its disks, at the reference
  load, and a unit above nominal +7 % is run in again or gets new disks; with 1 % for the uncertainty of
  that measurement no accepted unit exceeds +8 %, where even f_c +20 % only touches the setting (0.002
  deg, no alarm; 1.3 points of mu_s short of the alarm). The lining process itself stays at 10 %
  (3 sigma): the screen, not a tighter lining, takes the high tail (about 2 % of units, z > 2.1, on
  the high side). Not chosen: raising T_tl (195 N*m would put the 5.2 alarm at mu_s +14.5 % but lets a jam
  thrust deflect the primary path 2.38 mm, past the 2.3 mm LVDT threshold that 185 N*m already
  touches (2.30 mm in paper-5.3-jam, for less than its 0.05 s persistence), and at 200 N*m the tie bar
  starts to carry the jam thrust, so a jam would be attributed to the load path, against
  THSA-SAF-011); tightening f_c (wear and lubrication, it cannot be screened at acceptance, and
  f_c +20 % moves the alarm by only 1.7 points of mu_s). The limiter setting is taken at its nominal
  value, and that is the open end of this budget: at the screened corner (mu_s +8 %, f_c +20 %) a
  setting 1.6 % low (182 N*m) already slips 1.71 deg and fires the alarm (183 N*m slips 0.38 deg
  without one), while 195 N*m is too high for the jam side. A friction limiter set to about -1 % is
  not a realistic tolerance; closing it needs more room between the breakaway and the jam thrust
  (a lower no-back breakaway, a larger tie-bar clearance, or a jam criterion that tells one bounded
  slip from a jam), so T_tl's own tolerance is not in the campaign yet (issue 11).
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
depends_on: [gearbox.T_tl, noback.mu_s, screw.f_c, load_path.b_tb, monitor.jam_angle_threshold, monitor.jam_speed_threshold, monitor.lvdt_threshold]
reviewed: "e51c42c969cb6f4e"
exploration:
  strategy: nominal
  duration_s: [5, 10]
  load_N: [-29000, 29000]
  load_rate_N_s: 8000
  command_shapes: [hold, trapezoid, triangle, sine, steps]
  load_shapes: [constant, ramp, triangle, sine, steps]
  examples: {ci: 60, deep: 3000}
