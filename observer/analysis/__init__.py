"""Behaviour of the assembled bike against the thesis (issue 5 item 4 b-g): one module per analysis, each
with a `motobs analyze` sub-command writing JSON and a PNG like the thesis figure.

    steady_turn   constant-roll steady turns vs speed (7.4.1, Fig. 7.10)
    roll_step     roll step 0 -> 50 deg at 20 m/s (7.4.2, Fig. 7.11) and the turning radius (7.5)
    ride          the full non-linear model ridden by the thesis's test-function drivers (4.12)
"""
