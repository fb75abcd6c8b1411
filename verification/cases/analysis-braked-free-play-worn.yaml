id: analysis-braked-free-play-worn
title: Braked free play at a limit-load reversal with the gear train at its wear limit, mesh on the worse flank
description: >-
  The held state of freeplay-braked-reversal (motor unpowered, both power-off brakes engaged, +40 kN
  to -40 kN and back), run with the gear mesh backlash at its wear limit (gearbox.backlash_wear_limit,
  1.0 deg; or the configuration's own backlash if that is larger) and the mesh starting on each flank
  in turn, where a trim in either direction leaves it when the brakes engage. The worse flank crosses
  the whole backlash: the worst case the shipped case (mesh centred, drive off throughout) cannot show.
kind: analysis
analysis: braked_free_play_worn
source: "issue 11 (SAF-013's wear-limit build-up as evidence); paper section 2 (power-off brakes)"
config: full
verifies: [THSA-SAF-013]
