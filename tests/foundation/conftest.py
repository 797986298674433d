"""Shared fixtures: synthetic, physically plausible 800 Hz logs (observer/io/synthetic.py)."""
from __future__ import annotations

import pytest
import yaml

from observer.config import config_path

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


@pytest.fixture(scope="session")
def kinematic_daemon_config(tmp_path_factory):
    """configs/daemon.yaml with the baseline core: these tests are about the bus, DBC, tick assembly
    and MCAP path, which do not depend on the core; the thesis core is tested in tests/observer."""
    src = config_path("daemon.yaml")
    cfg = yaml.safe_load(src.read_text())

    def absolutise(node):
        if isinstance(node, dict):
            return {k: absolutise(v) for k, v in node.items()}
        if isinstance(node, str) and node.endswith((".dbc", ".yaml")) and (src.parent / node).exists():
            return str((src.parent / node).resolve())
        return node

    cfg = absolutise(cfg)
    cfg["observer"]["core"] = "kinematic"
    out = tmp_path_factory.mktemp("cfg") / "daemon.yaml"
    out.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return out


@pytest.fixture(scope="package", autouse=True)
def _kinematic_core(kinematic_daemon_config):
    # Package-wide (module fixtures run daemons too; ends with tests/foundation) and inherited by subprocesses (motobs run).
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MOTOBS_DAEMON_CONFIG", str(kinematic_daemon_config))
        yield
