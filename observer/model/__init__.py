"""The 11-DOF multibody core (thesis ch. 3-4, issue 4).

    layout.py       coordinates, interleaved state, the 21-entry input vector (the contract)
    params.py       BikeParams from a bike YAML (configs/bikes/README.md)
    generated/      closed-form kinematics written by tools/gen_eom.py (no sympy at run time)
    kane.py         Kane's equations K du/dt = f (full non-linear form), kinematic outputs, IMU point
    scheduled.py    the scheduled Hammerstein form dx/dt = A x + B u_in + R w, 800 Hz step
    linearise.py    steady states, numerical Jacobian, eigenvalues, named modes
    linear_tyre.py  linear slip-stiffness tyre (Meijaard benchmark, --rigid-tyres)
    tyre_law.py     MF 6.2 tyres + force modules as a force law for the analysis tools
"""
