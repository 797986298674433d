"""Shared fixtures for the tyre tests: the MFeval reference vectors and the thesis tyre files."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from observer.config import config_path
from observer.tyre.params import load_tir

DATA = Path(__file__).parent / "data"
VECTOR_FILES = ("MagicFormula61_Parameters.json", "MagicFormula62_Parameters.json")
THESIS_TYRES = ("dunlop_d211_front_initial", "dunlop_d211_front_tuned",
                "dunlop_d211_rear_initial", "dunlop_d211_rear_tuned")


def load_vectors(name: str):
    d = json.loads((DATA / name).read_text())
    rows = np.array(d["rows"], dtype=np.float64)
    cols = {k: rows[:, i] for i, k in enumerate(d["columns"])}
    return load_tir(DATA / d["tir"]), cols


def thesis_tyre(name: str):
    return load_tir(config_path("tyres", name + ".tir"))


@pytest.fixture(params=VECTOR_FILES)
def vectors(request):
    return load_vectors(request.param)


@pytest.fixture(params=THESIS_TYRES)
def thesis_params(request):
    return thesis_tyre(request.param)
