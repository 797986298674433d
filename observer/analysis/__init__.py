"""Behaviour of the assembled bike against the thesis (issue 5 item 4 b-g): one module per analysis, each
with a `motobs analyze` sub-command writing JSON and a PNG like the thesis figure.

    steady_turn   constant-roll steady turns vs speed (7.4.1, Fig. 7.10)
    roll_step     roll step 0 -> 50 deg at 20 m/s (7.4.2, Fig. 7.11) and the turning radius (7.5)
    ride          the full non-linear model ridden by the thesis's test-function drivers (4.12); also on
                  the numba observer.vehicle (ride_roll_vehicle)
    root_locus    modes upright 3-60 m/s and at 50 m/s, roll 0-50 deg (7.8, Figs. 7.18/7.19)
    thesis_kin    the thesis's own root-locus linearisation (tyre forces regressed on roll only, eq. 7.4)
    coastdown_4th 4th-gear coast-down; closed-throttle engine torque identified from the log (4.7, 7.2)
    scheduled_compare  the roll step on the scheduled 800 Hz form vs the non-linear form (4.10)
"""
