"""The .tir reader/writer: TNO syntax, unknown keys kept, round trip, clear errors."""
from __future__ import annotations

import pytest

from observer.config import ConfigError
from observer.tyre.params import IDX, REQUIRED, TyreParams, load_tir, write_tir
from observer.tyre.tir import TirSyntaxError, parse_tir, read_tir

from .conftest import DATA, THESIS_TYRES, thesis_tyre

SAMPLE = """[MDI_HEADER]
FILE_TYPE                ='tir'
FILE_VERSION             =3.0
! : TIRE_VERSION :      MF 6.2
$----------------------------------------------------------------units
[UNITS]
LENGTH                   ='meter'
[MODEL]
FITTYP                   = 62                $Magic Formula Version number
TYRESIDE                 = 'LEFT'            ! a "!" comment after a value
MY_VENDOR_KEY            = 'kept $ inside quotes'
[SHAPE]
{radial width}
 1.0    0.0
 1.0    0.4
[COEFFICIENTS]
PKY1                     = -2.2841E+01       $ scientific notation
QSX1                     = 1.5D-03           $ Fortran exponent
PCY1                     = 1                 $ integer
NEGATIVE_INT             = -7
"""


def test_parse_values_comments_sections():
    tir = parse_tir(SAMPLE, "sample.tir")
    assert tir.get("FILE_TYPE") == "tir"
    assert tir.get("FITTYP") == 62 and isinstance(tir.get("FITTYP"), int)
    assert tir.get("tyreside") == "LEFT"                     # keys are case-insensitive
    assert tir.get("MY_VENDOR_KEY") == "kept $ inside quotes"
    assert tir.get("PKY1") == -22.841
    assert tir.get("QSX1") == 1.5e-3
    assert tir.get("NEGATIVE_INT") == -7
    sec, entry = tir.find("FITTYP")
    assert sec.name == "MODEL" and entry.comment.startswith("$Magic")
    assert [s.name for s in tir.sections] == ["MDI_HEADER", "UNITS", "MODEL", "SHAPE", "COEFFICIENTS"]
    shape_raw = [e.raw for e in tir.sections[3].entries if e.key is None]
    assert shape_raw == ["{radial width}", " 1.0    0.0", " 1.0    0.4"]


def test_round_trip_keeps_every_key(tmp_path):
    for name in THESIS_TYRES:
        params = thesis_tyre(name)
        out = tmp_path / f"{name}.tir"
        write_tir(params, out)
        again = load_tir(out)
        assert list(params.tir.items()) == list(again.tir.items())
        assert (params.to_vector() == again.to_vector()).all()
    # unknown keys survive (the thesis's PCY2 is not an MF 6.2 coefficient)
    assert load_tir(tmp_path / "dunlop_d211_front_initial.tir").get("PCY2") == 0.86765


def test_round_trip_of_raw_sample(tmp_path):
    tir = parse_tir(SAMPLE, "sample.tir")
    p = tmp_path / "s.tir"
    from observer.tyre.tir import write_tir_file
    write_tir_file(tir, p)
    again = read_tir(p)
    assert list(tir.items()) == list(again.items())


def test_missing_required_key_names_file_and_key(tmp_path):
    text = (DATA / "MagicFormula61_Parameters.tir").read_text()
    text = "\n".join(line for line in text.splitlines() if not line.startswith("PKY4 "))
    bad = tmp_path / "no_pky4.tir"
    bad.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_tir(bad)
    assert str(bad) in str(err.value) and "PKY4" in str(err.value)


def test_every_required_key_is_checked(tmp_path):
    base = (DATA / "MagicFormula61_Parameters.tir").read_text().splitlines()
    for key in ("FNOMIN", "QSX13", "LATERAL_STIFFNESS", "SSZ4"):
        text = "\n".join(line for line in base if line.split(" ")[0] != key)
        path = tmp_path / f"no_{key}.tir"
        path.write_text(text)
        with pytest.raises(ConfigError, match=key):
            load_tir(path)
    assert set(REQUIRED) <= set(IDX)


def test_syntax_errors_name_the_line(tmp_path):
    with pytest.raises(TirSyntaxError, match=r"bad.tir:3"):
        parse_tir("[MODEL]\nFITTYP = 62\nPKY1 = not a number\n", "bad.tir")
    with pytest.raises(TirSyntaxError, match=r"bad.tir:2: unterminated"):
        parse_tir("[MODEL]\nTYRESIDE = 'LEFT\n", "bad.tir")
    with pytest.raises(TirSyntaxError, match=r"bad.tir:1: section"):
        parse_tir("[MODEL\n", "bad.tir")


def test_string_where_number_expected(tmp_path):
    text = (DATA / "MagicFormula61_Parameters.tir").read_text().replace("PKY1 = -2.83155e1", "PKY1 = 'x'")
    path = tmp_path / "str.tir"
    path.write_text(text)
    with pytest.raises(ConfigError, match="PKY1"):
        load_tir(path)


def test_missing_file_is_clear():
    with pytest.raises(FileNotFoundError, match="nope.tir"):
        load_tir("nope.tir")


def test_to_vector_layout():
    params = load_tir(DATA / "MagicFormula62_Parameters.tir")
    vec = params.to_vector()
    assert vec.dtype.name == "float64" and vec.shape == (len(IDX),)
    assert vec[IDX["PKY1"]] == params["PKY1"] == -28.3155
    assert vec[IDX["FZMAX"]] == float("inf")        # absent limit: unlimited
    assert vec[IDX["LMUX"]] == 1.0
    assert params.mx_form == "GENERAL"
    assert isinstance(params, TyreParams)


def test_non_positive_dimension_names_section_and_line(tmp_path):
    lines = (DATA / "MagicFormula61_Parameters.tir").read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.split(" ")[0] == "FNOMIN")
    lines[i] = "FNOMIN = -4000"
    path = tmp_path / "neg.tir"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match=rf"neg.tir: key '\[\w+\] FNOMIN \(line {i + 1}\)': expected a number > 0"):
        load_tir(path)


def test_writing_a_non_finite_value_is_an_error(tmp_path):
    params = load_tir(DATA / "MagicFormula62_Parameters.tir").replace(PKY1=float("nan"))
    with pytest.raises(ValueError, match=r"\[COEFFICIENTS\] PKY1: nan is not finite"):
        write_tir(params, tmp_path / "nan.tir")
    assert not (tmp_path / "nan.tir").exists()
