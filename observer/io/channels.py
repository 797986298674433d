"""The measured-log channel list, loaded from ``configs/channels.yaml``.

The YAML is the machine-readable CSV contract: channel names (CSV columns, in order, after the time
column ``t_s``), units, the sensor, the update rate and the plausible range. ``Sample.values``
(observer/api.py) uses the same order.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from observer.config import ConfigError, ConfigNode, config_path, load_yaml

#: The CSV contract of issue 2; channels.yaml must list exactly these, in this order.
CONTRACT_COLUMNS: tuple[str, ...] = (
    "t_s", "rpm", "throttle_pct", "gear", "ax_mps2", "ay_mps2", "az_mps2", "wx_radps", "wy_radps",
    "wz_radps", "wheel_front_radps", "wheel_rear_radps", "fork_mm", "rear_stroke_mm", "steer_stroke_mm",
    "brake_front_bar", "brake_rear_bar", "shaft_rpm", "gps_lat_deg", "gps_lon_deg", "gps_speed_mps",
)


@dataclass(frozen=True)
class Channel:
    name: str
    unit: str
    sensor: str
    rate_hz: float
    min: float
    max: float
    hold: bool  # slow channel: holds its last value between updates


@dataclass(frozen=True)
class ChannelSet:
    """All logged channels, in CSV order (time column excluded)."""

    channels: tuple[Channel, ...]
    time_column: str
    sample_rate_hz: float
    max_gap_periods: float
    source: str

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    @property
    def columns(self) -> tuple[str, ...]:
        """CSV columns in order: the time column then every channel."""
        return (self.time_column,) + self.names

    @property
    def period_s(self) -> float:
        return 1.0 / self.sample_rate_hz

    @property
    def index(self) -> dict[str, int]:
        return {c.name: i for i, c in enumerate(self.channels)}

    def __getitem__(self, name: str) -> Channel:
        for c in self.channels:
            if c.name == name:
                return c
        raise KeyError(f"unknown channel {name!r} (channels: {', '.join(self.names)})")

    def __len__(self) -> int:
        return len(self.channels)


def load_channels(path: str | Path | None = None) -> ChannelSet:
    """Load and validate a channel list (default ``configs/channels.yaml``)."""
    if path is None:
        return _default_channels()
    return _load(Path(path))


@lru_cache(maxsize=1)
def _default_channels() -> ChannelSet:
    return _load(config_path("channels.yaml"))


def _load(path: Path) -> ChannelSet:
    node = load_yaml(path)
    time_column = node.string("time_column")
    rate = node.number("sample_rate_hz", gt=0)
    max_gap = node.number("max_gap_periods", ge=1)
    raw = node.raw("channels")
    if not isinstance(raw, list) or not raw:
        raise ConfigError(path, "channels", "a non-empty list of channel mappings", raw)
    channels = []
    seen = set()
    for i, item in enumerate(raw):
        if not isinstance(item, dict):
            raise ConfigError(path, f"channels[{i}]", "a mapping", item)
        c = ConfigNode(item, path, f"channels[{i}]")
        name = c.string("name")
        if name in seen or name == time_column:
            raise c.error("name", "a unique channel name", name)
        seen.add(name)
        lo = c.number("min")
        hi = c.number("max")
        if hi <= lo:
            raise c.error("max", f"a number > min ({lo})", hi)
        channels.append(Channel(name=name, unit=c.string("unit"), sensor=c.string("sensor"),
                                rate_hz=c.number("rate_hz", gt=0, le=rate), min=lo, max=hi,
                                hold=c.boolean("hold")))
    cs = ChannelSet(tuple(channels), time_column, rate, max_gap, str(path))
    if path.resolve() == config_path("channels.yaml").resolve() and cs.columns != CONTRACT_COLUMNS:
        raise ConfigError(path, "channels", f"exactly the contract columns {CONTRACT_COLUMNS}", cs.columns)
    return cs
