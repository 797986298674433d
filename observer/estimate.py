"""The observer hook of the discovery tool (observer/discovery/innovations.py, PROVIDER_MODULE): the thesis
observer run offline over one measured log, its innovations named and scaled as the log's channels."""
from __future__ import annotations

import numpy as np

_CORES: dict = {}


def innovations_for_discovery(log_columns: dict[str, np.ndarray], config_path: str | None):
    """Innovations of the thesis observer (observer/estimator/thesis_observer.py) on the log's time base.

    ``rerun`` is None: refitting physical parameters through the observer is not offered yet."""
    from observer.discovery.innovations import innovations_from_estimate
    from observer.estimator.thesis_observer import ThesisObserver
    from observer.io.csvlog import LogData
    core = _CORES.get(config_path)
    if core is None:
        core = _CORES[config_path] = ThesisObserver(config_path)
    cols = {k: np.asarray(v, float) for k, v in log_columns.items()}
    est = core.run_log(LogData(cols, path="discovery"))
    return innovations_from_estimate(cols, est)
