"""4th-gear coast-down: closed-throttle torque identified from the log within 10 % (issue 5 item 4b)."""
import numpy as np
import pytest

from observer.analysis import coastdown_4th as cd
from observer.config import config_path

BIKE = str(config_path("bikes", "cbr600rr.yaml"))


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    return cd.simulate_log(BIKE, tmp_path_factory.mktemp("cd") / "coastdown_4th.csv")


def test_log_covers_14000_to_3000_rpm(log):
    d = cd.read_log(log)
    assert d["rpm"][0] == pytest.approx(14000.0, abs=20.0) and d["rpm"][-1] <= 3000.5
    assert np.all(np.diff(d["rpm"][::50]) < 0.0)           # falling (the release transient rings briefly)
    assert np.all(d["gear"] == 4)


def test_identified_torque_within_10pct(log):
    res = cd.identify(cd.read_log(log), BIKE)
    assert res["max_rel_error_4000_14000"] <= cd.TOLERANCE
    assert res["identified"]["torque_at_4000_nm"] < 0 and res["identified"]["slope_nm_per_rpm"] < 0


def test_missing_column_is_named(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t_s,rpm\n0,1000\n")
    with pytest.raises(ValueError, match="wheel_front_radps"):
        cd.read_log(p)


def test_bad_number_names_line(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t_s,rpm,wheel_front_radps\n0,1000,10\n0.01,x,10\n")
    with pytest.raises(ValueError, match="line 3"):
        cd.read_log(p)
