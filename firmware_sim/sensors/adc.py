"""The 16-bit analogue channel of the 2D sensor interface (6.5.1).

    digits = clip(round(raw / multiplier + noise), 0, 2^bits - 1)
    value  = digits * multiplier + offset                  (the 2D calibration, 6.5.1)

``raw`` is the sensor's physical output expressed in the channel's unit over its full scale (e.g. a
150 mm potentiometer's slider position 0..150 mm). The multiplier is full_scale / (2^bits - 1)
(e.g. 150/65535 mm per digit, 6.6.7). The offset is set by the "zero" dialog: the channel reads 0 at
the calibration position, offset = -digits(raw_at_zero) * multiplier, computed on the quantised digit
as the logger does. The channels sample at the logger's base rate (800 Hz; 6.5.1, each channel is
sampled at the base rate and averaged to its own rate: at 800 Hz one sample).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AdcChannel:
    full_scale: float                   # physical value at 2^bits - 1 digits
    bits: int = 16
    noise_digits_rms: float = 0.0
    raw_at_zero: float | None = None    # 'zero' calibration position; None: offset given directly
    offset: float = 0.0                 # used when raw_at_zero is None

    @property
    def max_digits(self) -> int:
        return (1 << self.bits) - 1

    @property
    def multiplier(self) -> float:
        return self.full_scale / self.max_digits

    @property
    def calibration_offset(self) -> float:
        if self.raw_at_zero is None:
            return self.offset
        return -float(np.round(self.raw_at_zero / self.multiplier)) * self.multiplier

    def digits(self, raw, rng: np.random.Generator | None = None) -> np.ndarray:
        x = np.asarray(raw, dtype=float) / self.multiplier
        if self.noise_digits_rms > 0 and rng is not None:
            x = x + rng.normal(0.0, self.noise_digits_rms, size=x.shape)
        return np.clip(np.round(x), 0, self.max_digits)

    def value(self, digits) -> np.ndarray:
        return np.asarray(digits, dtype=float) * self.multiplier + self.calibration_offset

    def measure(self, raw, rng: np.random.Generator | None = None) -> np.ndarray:
        """Raw physical signal -> calibrated channel value (quantised, clipped, with noise)."""
        return self.value(self.digits(raw, rng))
