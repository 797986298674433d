"""Independent seeded noise streams, one per sensor.

Each stream is ``SeedSequence(entropy=seed, spawn_key=(crc32(name),))``: keyed by the sensor's name,
not by creation order, so adding or removing a sensor never changes another sensor's noise.
"""
from __future__ import annotations

import zlib

import numpy as np


def sensor_rng(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(zlib.crc32(name.encode()),)))
