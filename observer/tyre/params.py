"""MF 6.2 tyre parameters: a validated object built from a ``.tir`` file, and its flat float64 vector.

``load_tir(path) -> TyreParams``; ``write_tir(params, path)``; ``params.to_vector()`` packs the
parameters the model uses into a float64 array in the order of ``PARAM_NAMES`` (index ``IDX[name]``),
which the numba scalar path (``mf62_scalar.tyre_scalar``) reads.

What is required: every MF 6.1/6.2 coefficient the steady-state equations use (appendix A; MFeval
Solver.m). A missing one is a ``ConfigError`` naming the file and the key. Scale factors (``L*``)
default to 1 and the input limits (``FZMAX``, ``KPUMIN`` ...) to "no limit", as an absent limit means
none. Unknown keys (other software's, or ones MF 6.2 does not have, e.g. the thesis's PCY2) are kept
and written back unchanged.

Project keys (not TNO), optional:
  [MODEL] MX_FORM = 'GENERAL' | 'MOTORCYCLE'   which Mx equation (see mf62.py); default GENERAL.
  [MC_PROFILE] PROFILE_A1..A4, PROFILE_B1..B3, PROFILE_C1..C4   tyre contour (profile.py, Tables 5.9/5.10).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from observer.config import ConfigError
from observer.tyre.tir import TirFile, Value, read_tir, write_tir_file

_INF = math.inf

# Scale factors: default 1 when absent (TNO convention for unused scalings).
SCALING = (
    "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY",
    "LTR", "LRES", "LXAL", "LYKA", "LVYKA", "LS", "LKYC", "LKZC", "LVMX", "LMX", "LMY",
)

# Operating limits: absent means unlimited (only used when the model applies limits, mode 1xx).
LIMITS = {
    "FZMIN": 0.0, "FZMAX": _INF, "KPUMIN": -_INF, "KPUMAX": _INF, "ALPMIN": -_INF, "ALPMAX": _INF,
    "CAMMIN": -_INF, "CAMMAX": _INF, "PRESMIN": -_INF, "PRESMAX": _INF,
}

# Required: dimensions, operating conditions, vertical/structural and all force/moment coefficients.
REQUIRED = (
    "LONGVL", "VXLOW", "UNLOADED_RADIUS", "INFLPRES", "NOMPRES", "FNOMIN", "VERTICAL_STIFFNESS",
    "BREFF", "DREFF", "FREFF", "Q_RE0", "Q_V1", "PFZ1",
    "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS",
    "PCFX1", "PCFX2", "PCFX3", "PCFY1", "PCFY2", "PCFY3",
    # longitudinal (A.1)
    "PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
    "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4",
    "RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1",
    # overturning (A.3)
    "QSX1", "QSX2", "QSX3", "QSX4", "QSX5", "QSX6", "QSX7", "QSX8", "QSX9", "QSX10", "QSX11",
    "QSX12", "QSX13", "QSX14", "PPMX1",
    # lateral (A.2)
    "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5",
    "PKY1", "PKY2", "PKY3", "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2",
    "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5",
    "RBY1", "RBY2", "RBY3", "RBY4", "RCY1", "REY1", "REY2", "RHY1", "RHY2",
    "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6",
    # rolling resistance (A.4)
    "QSY1", "QSY2", "QSY3", "QSY4", "QSY5", "QSY6", "QSY7", "QSY8",
    # aligning (A.5)
    "QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1",
    "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11",
    "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3", "QHZ4", "PPZ1", "PPZ2",
    "SSZ1", "SSZ2", "SSZ3", "SSZ4",
)

MX_FORMS = {"GENERAL": 0, "MOTORCYCLE": 1}

# Vector layout: required, scalings, limits, then the Mx-form switch.
PARAM_NAMES: tuple[str, ...] = REQUIRED + SCALING + tuple(LIMITS) + ("MX_FORM",)
IDX: dict[str, int] = {name: i for i, name in enumerate(PARAM_NAMES)}
N_PARAMS = len(PARAM_NAMES)

PROFILE_KEYS = ("PROFILE_A1", "PROFILE_A2", "PROFILE_A3", "PROFILE_A4",
                "PROFILE_B1", "PROFILE_B2", "PROFILE_B3",
                "PROFILE_C1", "PROFILE_C2", "PROFILE_C3", "PROFILE_C4")


class TyreParams:
    """Validated MF 6.2 parameter set. ``p["PKY1"]`` reads a value; ``p.tir`` is the full file."""

    def __init__(self, tir: TirFile):
        self.tir = tir
        self.path = tir.path
        values: dict[str, float] = {}
        for key in REQUIRED:
            values[key] = self._number(key, required=True)
        for key in SCALING:
            values[key] = self._number(key, default=1.0)
        for key, default in LIMITS.items():
            values[key] = self._number(key, default=default)
        form = str(tir.get("MX_FORM", "GENERAL")).upper()
        if form not in MX_FORMS:
            raise ConfigError(self.path, "[MODEL] MX_FORM", "'GENERAL' or 'MOTORCYCLE'", form)
        values["MX_FORM"] = float(MX_FORMS[form])
        fittyp = tir.get("FITTYP", 62)
        if fittyp not in (61, 62):
            raise ConfigError(self.path, "[MODEL] FITTYP", "61 or 62 (MF 6.1/6.2 equations)", fittyp)
        for key in ("UNLOADED_RADIUS", "FNOMIN", "NOMPRES", "LONGVL", "VERTICAL_STIFFNESS",
                    "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS", "VXLOW"):
            if not values[key] > 0:
                raise ConfigError(self.path, self._where(key), "a number > 0", values[key])
        self.values = values

    def _where(self, key: str) -> str:
        """'[SECTION] KEY (line N)' for error messages (the line when the key came from a file)."""
        hit = self.tir.find(key)
        if hit is None:
            return key
        sec, entry = hit
        return f"[{sec.name}] {key}" + (f" (line {entry.line_no})" if entry.line_no else "")

    def _number(self, key: str, required: bool = False, default: float | None = None) -> float:
        hit = self.tir.find(key)
        if hit is None:
            if required:
                raise ConfigError(self.path, key, "a value (required by the MF 6.2 equations); key missing")
            return float(default)  # type: ignore[arg-type]
        entry = hit[1]
        if isinstance(entry.value, str) or isinstance(entry.value, bool):
            raise ConfigError(self.path, self._where(key), "a number", entry.value)
        return float(entry.value)

    # -- access --------------------------------------------------------------
    def __getitem__(self, key: str) -> float:
        return self.values[key.upper()]

    def get(self, key: str, default=None):
        """Any key of the file (model parameter or not)."""
        key = key.upper()
        if key in self.values:
            return self.values[key]
        return self.tir.get(key, default)

    @property
    def mx_form(self) -> str:
        return "MOTORCYCLE" if self.values["MX_FORM"] == 1.0 else "GENERAL"

    def to_vector(self) -> np.ndarray:
        """float64 array in PARAM_NAMES order, for the numba scalar path."""
        return np.array([self.values[n] for n in PARAM_NAMES], dtype=np.float64)

    def replace(self, **changes: Value) -> "TyreParams":
        """A copy with some keys changed (added to [COEFFICIENTS] if absent)."""
        import copy
        tir = copy.deepcopy(self.tir)
        for key, value in changes.items():
            section = "MODEL" if key.upper() in ("MX_FORM", "FITTYP") else "COEFFICIENTS"
            tir.set(key, value, section=section)
        return TyreParams(tir)

    def __repr__(self) -> str:
        return f"TyreParams({self.path!r}, FNOMIN={self['FNOMIN']:g} N, R0={self['UNLOADED_RADIUS']:g} m)"


def load_tir(path: str | Path) -> TyreParams:
    """Read and validate a .tir file. Errors name the file (and line or key)."""
    return TyreParams(read_tir(path))


def write_tir(params: TyreParams | TirFile, path: str | Path) -> None:
    """Write every key (known or not) back in TNO .tir syntax."""
    write_tir_file(params.tir if isinstance(params, TyreParams) else params, path)
