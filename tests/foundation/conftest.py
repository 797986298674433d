"""Shared fixtures: synthetic, physically plausible 800 Hz logs (observer/io/synthetic.py)."""
from __future__ import annotations

import pytest

from observer.io.channels import load_channels
from observer.io.csvlog import read_log, write_log
from observer.io.layout import logger_layout
from observer.io.synthetic import synthetic_log


@pytest.fixture(scope="session")
def channels():
    return load_channels()


@pytest.fixture(scope="session")
def layout():
    return logger_layout()


@pytest.fixture(scope="session")
def log_csv(tmp_path_factory):
    """3 s synthetic ride starting at t = 12.5 s (not zero, to catch time-base mistakes)."""
    path = tmp_path_factory.mktemp("logs") / "ride.csv"
    write_log(path, synthetic_log(3.0, seed=1, t0=12.5))
    return path


@pytest.fixture(scope="session")
def log_data(log_csv):
    return read_log(log_csv)
