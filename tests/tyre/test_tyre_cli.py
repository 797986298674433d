"""motobs tyre eval / plot."""
from __future__ import annotations

import csv

import numpy as np
import pytest

from observer.cli.main import main
from observer.config import config_path

from .conftest import DATA, load_vectors


def test_eval_mode_221_reproduces_mfeval(tmp_path):
    params, c = load_vectors("MagicFormula62_Parameters.json")
    inp = tmp_path / "in.csv"
    with inp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["fz_n", "kappa", "alpha_rad", "gamma_rad", "vx_mps", "pressure_pa", "note"])
        for i in range(len(c["fz"])):
            w.writerow([repr(float(c[k][i])) for k in ("fz", "kappa", "alpha", "gamma", "vx", "pressure")] + [f"p{i}"])
    out = tmp_path / "out.csv"
    assert main(["tyre", "eval", "--tir", str(DATA / "MagicFormula62_Parameters.tir"), "--in", str(inp),
                 "--out", str(out), "--mode", "221"]) == 0
    rows = list(csv.DictReader(out.open()))
    assert rows[3]["note"] == "p3"
    for col, ref in (("fx_n", "Fx"), ("fy_n", "Fy"), ("mx_nm", "Mx"), ("my_nm", "My"), ("mz_nm", "Mz"),
                     ("kxk_n", "Kxk"), ("kya_n_per_rad", "Kya"), ("sigmax_m", "sigmax"), ("sigmay_m", "sigmay")):
        got = np.array([float(r[col]) for r in rows])
        assert np.all(np.abs(got - c[ref]) <= 1e-6 * np.max(np.abs(c[ref]))), col


def test_eval_errors_name_file_line_column(tmp_path, capsys):
    tir = str(config_path("tyres", "dunlop_d211_front_initial.tir"))
    bad = tmp_path / "bad.csv"
    bad.write_text("fz_n,kappa,alpha_rad,gamma_rad\n1000,0,0,0\n")
    assert main(["tyre", "eval", "--tir", tir, "--in", str(bad), "--out", str(tmp_path / "o.csv")]) == 2
    assert "vx_mps" in capsys.readouterr().err
    bad.write_text("fz_n,kappa,alpha_rad,gamma_rad,vx_mps\n1000,0,0,0,20\n1000,x,0,0,20\n")
    assert main(["tyre", "eval", "--tir", tir, "--in", str(bad), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "bad.csv:3" in err and "kappa" in err


def test_eval_default_mode_without_pressure_column(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("fz_n,kappa,alpha_rad,gamma_rad,vx_mps\n1500,0,0.03,0.87,20\n-10,0.1,0.1,0.5,0\n")
    out = tmp_path / "out.csv"
    assert main(["tyre", "eval", "--tir", str(config_path("tyres", "dunlop_d211_front_tuned.tir")),
                 "--in", str(inp), "--out", str(out), "--extra"]) == 0
    rows = list(csv.DictReader(out.open()))
    assert float(rows[0]["fy_n"]) < -1000 and float(rows[0]["trail_m"]) > 0
    assert float(rows[1]["fy_n"]) == 0.0 and float(rows[1]["fx_n"]) == 0.0


def test_plot_writes_pngs(tmp_path):
    out = tmp_path / "plots"
    assert main(["tyre", "plot", "--tir", str(config_path("tyres", "dunlop_d211_rear_tuned.tir")),
                 "--out", str(out)]) == 0
    for name in ("fx_kappa.png", "fy_alpha.png", "camber_thrust.png", "mz_alpha.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
