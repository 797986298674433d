"""Measured-log CSV: contract, round trip, and every rejection with file:line:column."""
from __future__ import annotations

import numpy as np
import pytest

from observer.io.channels import CONTRACT_COLUMNS
from observer.io.csvlog import LogFormatError, read_log, write_log
from observer.io.synthetic import synthetic_log


def test_channels_yaml_is_the_contract(channels):
    assert channels.columns == CONTRACT_COLUMNS
    assert channels.sample_rate_hz == 800
    assert channels["gps_lat_deg"].hold and channels["gear"].hold and not channels["rpm"].hold


def test_round_trip_keeps_extra_columns(tmp_path):
    cols = synthetic_log(0.5, seed=3)
    cols["lap"] = np.where(cols["t_s"] > 0.25, 2.0, 1.0)
    p = tmp_path / "a.csv"
    write_log(p, cols)
    log = read_log(p)
    assert log.n_rows == 400
    assert log.extra_columns == ("lap",)
    for name, v in cols.items():
        np.testing.assert_allclose(log[name], v, rtol=1e-11, atol=1e-9)
    header = p.read_text().splitlines()[0].split(",")
    assert header[:21] == list(CONTRACT_COLUMNS) and header[-1] == "lap"


def _write(tmp_path, text):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    return p


def _good_text(rows=5):
    cols = synthetic_log(rows / 800, seed=2, noise=False)
    buf = []
    names = list(cols)
    buf.append(",".join(names))
    for i in range(rows):
        buf.append(",".join(repr(float(cols[n][i])) for n in names))
    return names, buf


def _error(tmp_path, lines) -> LogFormatError:
    p = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(LogFormatError) as exc:
        read_log(p)
    assert str(p) in str(exc.value)
    return exc.value


def test_missing_column(tmp_path):
    names, lines = _good_text()
    j = names.index("brake_rear_bar")
    lines = [",".join(c for k, c in enumerate(l.split(",")) if k != j) for l in lines]
    err = _error(tmp_path, lines)
    assert err.line == 1 and "missing column 'brake_rear_bar'" in str(err)


def test_duplicated_column(tmp_path):
    names, lines = _good_text()
    lines = [l + "," + l.split(",")[1] for l in lines]
    err = _error(tmp_path, lines)
    assert err.line == 1 and err.column == len(names) + 1 and "duplicated" in str(err)


@pytest.mark.parametrize("cell, what", [("abc", "not a number"), ("", "not a number"),
                                        ("nan", "not a finite number"), ("inf", "not a finite number")])
def test_bad_cell_names_line_and_column(tmp_path, cell, what):
    names, lines = _good_text()
    j = names.index("fork_mm")
    cells = lines[3].split(",")
    cells[j] = cell
    lines[3] = ",".join(cells)
    err = _error(tmp_path, lines)
    assert (err.line, err.column, err.column_name) == (4, j + 1, "fork_mm")
    assert what in str(err) and f":4:{j + 1}:" in str(err)


def test_wrong_cell_count(tmp_path):
    names, lines = _good_text()
    lines[2] = lines[2] + ",1.0"
    err = _error(tmp_path, lines)
    assert err.line == 3 and "wrong number of cells" in str(err)


def test_blank_line_inside_is_a_missing_row(tmp_path):
    names, lines = _good_text()
    lines.insert(3, "")
    err = _error(tmp_path, lines)
    assert err.line == 4 and "blank line" in str(err)


@pytest.mark.parametrize("dt_factor", [0.0, -1.0])
def test_time_not_strictly_increasing(tmp_path, dt_factor):
    names, lines = _good_text()
    prev = float(lines[2].split(",")[0])
    cells = lines[3].split(",")
    cells[0] = repr(prev + dt_factor / 800)
    lines[3] = ",".join(cells)
    err = _error(tmp_path, lines)
    assert (err.line, err.column, err.column_name) == (4, 1, "t_s")
    assert "not strictly increasing" in str(err)


def test_gap_of_two_periods_is_allowed_three_is_not(tmp_path):
    names, lines = _good_text(8)
    ok = lines[:4] + lines[5:]          # one row missing: 2 periods
    p = _write(tmp_path, "\n".join(ok) + "\n")
    assert read_log(p).n_rows == 7
    bad = lines[:4] + lines[6:]         # two rows missing: 3 periods
    err = _error(tmp_path, bad)
    assert (err.line, err.column) == (5, 1) and "gap" in str(err)


def test_empty_and_header_only(tmp_path):
    with pytest.raises(LogFormatError, match="empty file"):
        read_log(_write(tmp_path, ""))
    names, lines = _good_text()
    with pytest.raises(LogFormatError, match="no data rows"):
        read_log(_write(tmp_path, lines[0] + "\n"))


def test_reader_never_drops_rows(tmp_path):
    cols = synthetic_log(2.0, seed=4)
    p = tmp_path / "b.csv"
    write_log(p, cols)
    n_lines = len(p.read_text().splitlines())
    assert read_log(p).n_rows == n_lines - 1 == 1600
