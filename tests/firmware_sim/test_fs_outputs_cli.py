"""Output files (measured CSV in the foundation format, truth CSV, meta JSON) and the CLI."""
import json

import numpy as np
import pytest

from firmware_sim.sensors.kinematic import steady_turn
from test_fs_sensors import ORIGIN
from firmware_sim.cli import EXIT_PLANT_UNAVAILABLE
from firmware_sim.effects import parse_effects
from firmware_sim.outputs import TRUTH_COLUMNS, output_paths, write_simulation, write_truth
from firmware_sim.sensors import SensorSuite
from observer.cli.main import main
from observer.io.csvlog import read_log


def _truth_columns(n):
    t = np.arange(n) / 800.0
    cols = {c: np.zeros(n) for c in TRUTH_COLUMNS}
    cols["t_s"] = t
    cols["speed_mps"] = np.full(n, 20.0)
    return cols


def test_write_simulation_files(tmp_path):
    truth, _ = steady_turn(duration_s=1.0)
    effects = parse_effects(["gyro_bias:axis=y,radps=0.003"])
    measured = SensorSuite(ORIGIN, seed=4).measure(truth)
    paths = write_simulation(tmp_path / "run.csv", measured, _truth_columns(len(measured["t_s"])),
                             scenario="steady_turn", track="nutts_like", seed=4, effects=effects)
    log = read_log(paths["measured"])                      # the foundation reader accepts it
    assert log.n_rows == len(measured["t_s"])
    np.testing.assert_allclose(log["az_mps2"], measured["az_mps2"], atol=1e-6)
    header = paths["truth"].read_text().splitlines()[0].split(",")
    assert tuple(header[:len(TRUTH_COLUMNS)]) == TRUTH_COLUMNS
    meta = json.loads(paths["meta"].read_text())
    assert meta["scenario"] == "steady_turn" and meta["seed"] == 4 and meta["track"] == "nutts_like"
    assert meta["effects"][0] == {"name": "gyro_bias", "acts_in": "sensor", "params": {"axis": "y", "radps": 0.003}}
    assert meta["log_rate_hz"] == pytest.approx(800.0) and meta["truth_rate_hz"] == pytest.approx(800.0)
    half = {c: v[::2] for c, v in _truth_columns(len(measured["t_s"])).items()}     # rates come from the data
    m2 = write_simulation(tmp_path / "half.csv", measured, half, scenario="steady_turn", track="nutts_like",
                          seed=4, effects=effects)
    assert json.loads(m2["meta"].read_text())["truth_rate_hz"] == pytest.approx(400.0)
    # same seed -> byte-identical measured file
    again = write_simulation(tmp_path / "again.csv", SensorSuite(ORIGIN, seed=4).measure(truth),
                             _truth_columns(len(measured["t_s"])), scenario="steady_turn", track="nutts_like",
                             seed=4, effects=effects)
    assert again["measured"].read_bytes() == paths["measured"].read_bytes()


def test_output_paths_and_truth_errors(tmp_path):
    p = output_paths("dir/run.csv")
    assert str(p["truth"]) == "dir/run.truth.csv" and str(p["meta"]) == "dir/run.meta.json"
    with pytest.raises(ValueError, match="must name a .csv"):
        output_paths("run.txt")
    cols = _truth_columns(10)
    del cols["slip_ratio_rear"]
    with pytest.raises(ValueError, match="missing columns: slip_ratio_rear"):
        write_truth(tmp_path / "t.csv", cols)
    cols = _truth_columns(10)
    cols["fz_front_n"][3] = np.nan
    with pytest.raises(ValueError, match="'fz_front_n' is not finite at row 5"):
        write_truth(tmp_path / "t.csv", cols)


def test_cli_list_effects(capsys):
    assert main(["simulate", "--list-effects"]) == 0
    out = capsys.readouterr().out
    for name in ("imu_engine_vibration", "gyro_bias", "headwind", "road_grade"):
        assert name in out


def test_cli_simulate_without_plant_says_so(tmp_path, capsys, monkeypatch):
    import firmware_sim.cli as cli
    monkeypatch.setattr(cli, "_plant_factory", lambda: None)      # as before firmware_sim/plant.py existed
    rc = main(["simulate", "--scenario", "lap", "--laps", "1", "--effect", "aero_drag:scale=1.2",
               "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert rc == EXIT_PLANT_UNAVAILABLE and "not available yet" in err
    assert not (tmp_path / "x.csv").exists()
    assert main(["simulate", "--effect", "aero_drag:scale=9", "--out", str(tmp_path / "x.csv")]) == 2
    assert "outside" in capsys.readouterr().err
    assert main(["simulate", "--track", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "x.csv")]) == 2


def test_cli_list_tracks(capsys):
    assert main(["simulate", "--list-tracks"]) == 0
    out = capsys.readouterr().out
    assert "nutts_like" in out and "planned lap" in out and "apex" in out


def test_cli_simulate_wiring_with_a_replay_double(tmp_path, monkeypatch, capsys):
    """The CLI path once a plant exists, exercised with the replay test double (not a plant)."""
    import firmware_sim.cli as cli
    from test_fs_runner import ReplayDouble
    monkeypatch.setattr(cli, "_plant_factory", lambda: (lambda track, mods: ReplayDouble(10.5)))
    out = tmp_path / "turn.csv"
    assert main(["simulate", "--scenario", "steady_turn", "--seed", "5", "--effect", "headwind:mps=2",
                 "--out", str(out)]) == 0
    log = read_log(out)
    assert log.t_s[-1] == pytest.approx(10.0, abs=2e-3)
    meta = json.loads(out.with_suffix(".meta.json").read_text())
    assert meta["scenario"] == "steady_turn" and meta["seed"] == 5 and meta["effects"][0]["name"] == "headwind"
    assert "measured:" in capsys.readouterr().out
