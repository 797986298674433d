"""YAML configuration with validation.

Every error names the file, the key path and what was expected, e.g.::

    configs/bikes/cbr600rr.yaml: key 'front_suspension.spring_rate_npm': expected a number > 0, got -3

Usage: ``node = load_yaml(path)`` then typed accessors on the node::

    k = node.child("front_suspension").number("spring_rate_npm", gt=0)
    table = node.child("damping").array("speed_mps", ndim=1)

Accessors never invent defaults silently: pass ``default=`` where a default is part of the design.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import numpy as np
import yaml

_MISSING = object()


class ConfigError(ValueError):
    """A configuration value is missing or wrong. str() names file, key path and expectation."""

    def __init__(self, file: str | Path, key_path: str, expected: str, got: Any = _MISSING):
        self.file = str(file)
        self.key_path = key_path
        self.expected = expected
        self.got = got
        msg = f"{self.file}: key '{key_path}': expected {expected}"
        if got is not _MISSING:
            msg += f", got {got!r}"
        super().__init__(msg)


class ConfigNode:
    """A mapping read from a YAML file, remembering where it came from."""

    def __init__(self, data: dict, file: str | Path, path: str = ""):
        if not isinstance(data, dict):
            raise ConfigError(file, path or "<root>", "a mapping", data)
        self.data = data
        self.file = str(file)
        self.path = path

    # -- helpers -------------------------------------------------------------
    def key_path(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, expected: str, got: Any = _MISSING) -> ConfigError:
        return ConfigError(self.file, self.key_path(key), expected, got)

    def __contains__(self, key: str) -> bool:
        return key in self.data

    def keys(self) -> Iterator[str]:
        return iter(self.data.keys())

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, "a value (key is missing)")
            return default
        return self.data[key]

    # -- typed accessors -----------------------------------------------------
    def child(self, key: str, default: Any = _MISSING) -> "ConfigNode":
        value = self.raw(key, default)
        if value is None and default is not _MISSING:
            value = {}
        if not isinstance(value, dict):
            raise self.error(key, "a mapping", value)
        return ConfigNode(value, self.file, self.key_path(key))

    def number(self, key: str, default: Any = _MISSING, *, gt: float | None = None,
               ge: float | None = None, lt: float | None = None, le: float | None = None) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, "a number", value)
        value = float(value)
        if not np.isfinite(value):
            raise self.error(key, "a finite number", value)
        for bound, ok, text in ((gt, lambda v, b: v > b, ">"), (ge, lambda v, b: v >= b, ">="),
                                (lt, lambda v, b: v < b, "<"), (le, lambda v, b: v <= b, "<=")):
            if bound is not None and not ok(value, bound):
                raise self.error(key, f"a number {text} {bound}", value)
        return value

    def integer(self, key: str, default: Any = _MISSING, *, ge: int | None = None,
                le: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, "an integer", value)
        if ge is not None and value < ge:
            raise self.error(key, f"an integer >= {ge}", value)
        if le is not None and value > le:
            raise self.error(key, f"an integer <= {le}", value)
        return value

    def string(self, key: str, default: Any = _MISSING, *, choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.error(key, "a string", value)
        if choices is not None and value not in choices:
            raise self.error(key, f"one of {', '.join(choices)}", value)
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, "true or false", value)
        return value

    def array(self, key: str, default: Any = _MISSING, *, ndim: int | None = None,
              shape: tuple[int | None, ...] | None = None, increasing: bool = False) -> np.ndarray:
        value = self.raw(key, default)
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise self.error(key, "a numeric list", value) from None
        if ndim is not None and arr.ndim != ndim:
            raise self.error(key, f"a {ndim}-D numeric list", value)
        if shape is not None:
            if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
                raise self.error(key, f"a numeric list of shape {shape}", f"shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise self.error(key, "finite numbers", value)
        if increasing and (arr.ndim != 1 or np.any(np.diff(arr) <= 0)):
            raise self.error(key, "strictly increasing numbers", value)
        return arr

    def path_value(self, key: str, default: Any = _MISSING) -> Path:
        """A file path, resolved relative to the YAML file's folder."""
        value = self.string(key, default)
        p = Path(value)
        return p if p.is_absolute() else (Path(self.file).parent / p)


def load_yaml(path: str | Path) -> ConfigNode:
    """Read a YAML file into a ConfigNode; a syntax error names the file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(path, "<file>", "a readable file", str(exc)) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"
        raise ConfigError(path, "<file>", f"valid YAML ({where}: {getattr(exc, 'problem', exc)})") from None
    if data is None:
        data = {}
    return ConfigNode(data, path)


def repo_root() -> Path:
    """The checkout (or installed tree) that holds configs/ and can_dbc/."""
    here = Path(__file__).resolve().parent.parent
    return here


def config_path(*parts: str) -> Path:
    """Path to a file under configs/ (e.g. config_path('bikes', 'cbr600rr.yaml'))."""
    return repo_root() / "configs" / Path(*parts)
