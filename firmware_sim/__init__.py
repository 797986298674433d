"""firmware_sim: the data logger's firmware and the truth plant that produces measured logs (issue 6).

    track.py      closed centrelines (straights, arcs, Fresnel clothoids), elevation, GPS origin
    rider.py      lap planning (speed profile, gears, roll target) and the lap rider's closed loop
    control.py    DriverCommand / RiderObservation and the rider's controllers
    scenarios.py  straight, steady_turn, roll_step, coast-down riders
    sensors/      TruthSignals (the plant's output) -> the 2D logger's 800 Hz channels
    effects.py    the hidden-effect catalogue and where each effect acts
    simulate.py   the loop and the Plant protocol the truth plant implements
    outputs.py    PATH.csv, PATH.truth.csv, PATH.meta.json
    cli.py        motobs simulate
See ARCHITECTURE.md "Simulator".
"""
