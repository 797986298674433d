"""Motorcycle subsystems as inputs of the 11-DOF model (thesis 4.5-4.7): the Hammerstein input stage.

One module per subsystem, each with a parameter dataclass built from a ConfigNode section of the bike
YAML and numba scalar kernels for the 800 Hz path; ``assemble`` builds the 21-entry u_in of Table 4.9
(observer/model/layout.py). Entry point: ``BikeForces.from_file(path)``.
"""
from observer.forces.assemble import (DIAG_NAMES, DRIVER_INDEX, DRIVER_NAMES, TYRE_NAMES, BikeForces,
                                      assemble_u_in, frame_angular_velocity_approx)

__all__ = ["BikeForces", "assemble_u_in", "frame_angular_velocity_approx", "DRIVER_NAMES", "DRIVER_INDEX",
           "TYRE_NAMES", "DIAG_NAMES"]
