id: analysis-internal-jam-boundary
title: Internal jam magnitude sweep - every magnitude detected or provably harmless
description: >-
  Steps of load-independent screw-nut friction from 5 kN to 40 kN at 2 s while trimming down at
  15 mm/s under 15 kN tension, then bisection of the boundary between jams the drive absorbs and
  jams the monitors detect. A magnitude below the boundary must be harmless: no torque-limiter slip,
  current within I_max, tracking error within the THSA-PER-001 limit.
kind: analysis
analysis: internal_jam_boundary
source: paper section 3.4 (internal jam as a friction step); issue 4 (detection boundary)
config: full
verifies: [THSA-SAF-012]
