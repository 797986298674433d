"""Sensor and logger models (thesis ch. 6): truth signals (1600 Hz) -> the 800 Hz measured log.

    from firmware_sim.sensors import TruthSignals, SensorSuite
    columns = SensorSuite(track.origin, seed=1, mods=sensor_modifications(effects)).measure(truth)
"""
from firmware_sim.sensors.truth import TruthSignals, rotation_n_a, specific_force_from_kinematics
from firmware_sim.sensors.suite import LoggerStream, SensorSuite, load_sensor_config

__all__ = ["TruthSignals", "SensorSuite", "LoggerStream", "load_sensor_config", "rotation_n_a",
           "specific_force_from_kinematics"]
