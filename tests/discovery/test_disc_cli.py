"""`motobs diagnose` end to end on CSV files in the foundation format."""
import json

import numpy as np
import pytest

from observer.cli.main import main
from observer.discovery.logdata import LogError, load_log

from .synth import make_lap_log


@pytest.fixture(scope="module")
def biased_csv(tmp_path_factory):
    csvlog = pytest.importorskip("observer.io.csvlog")
    log, _ = make_lap_log(4.2, seed=41, gyro_bias=(0.0, 0.0, 0.012))
    path = tmp_path_factory.mktemp("diag") / "biased.csv"
    csvlog.write_log(path, log.columns)
    return path


def test_list_causes_names_every_effect(capsys):
    assert main(["diagnose", "--list-causes"]) == 0
    out = capsys.readouterr().out
    for name in ("imu_engine_vibration", "gyro_bias", "wheel_radius_error", "channel_delay", "stroke_sensor_offset",
                 "road_grade", "rider_lean", "tyre_lateral_grip", "mass_offset", "aero_drag", "brake_gain", "headwind"):
        assert name in out


def test_diagnose_writes_json_and_report(biased_csv, tmp_path, capsys):
    out_json = tmp_path / "out.json"
    rep = tmp_path / "report"
    assert main(["diagnose", str(biased_csv), "--json", str(out_json), "--report", str(rep), "--no-observer"]) == 0
    d = json.loads(out_json.read_text())
    assert d["verdict"] == "effects_found"
    f = d["findings"][0]
    assert set(f) >= {"cause", "confidence", "parameters", "evidence", "gain"}
    assert set(f["gain"]) >= {"channels", "metric", "before", "after", "heldout"}
    assert f["cause"] == "gyro_bias" and f["parameters"]["axis"] == "z"
    assert f["parameters"]["radps"] == pytest.approx(0.012, rel=0.25)
    md = (rep / "report.md").read_text()
    assert "gyro_bias" in md and "Verdict: effects_found" in md
    for png in ("spectra.png", "order_map.png", "lap_average.png", "before_after_1.png"):
        assert (rep / png).stat().st_size > 1000
    assert "verdict: effects_found" in capsys.readouterr().out


def test_diagnose_refuses_truth_and_meta_files(tmp_path, capsys):
    truth = tmp_path / "run.truth.csv"
    truth.write_text("t_s,speed_mps\n0,1\n")
    assert main(["diagnose", str(truth), "--json", str(tmp_path / "o.json")]) == 1
    assert "truth" in capsys.readouterr().err
    with pytest.raises(LogError):
        load_log(tmp_path / "run.meta.json")


def test_diagnose_reports_bad_input_with_location(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,rpm\n0.0,1000\n0.00125,abc\n")
    assert main(["diagnose", str(bad), "--json", str(tmp_path / "o.json")]) == 1
    err = capsys.readouterr().err
    assert "bad.csv" in err
