"""MagfixError.file: the path of the file an error is in (None for frames)."""

from __future__ import annotations

import json

import pandas as pd
import pytest

import magfix
from conftest import FIXTURES

STATIONS = FIXTURES / "volve" / "F-4_stations.csv"
REF = {"field_nt": 50000.0, "dip_deg": 72.0, "declination_deg": 4.0}


def test_a_survey_file_error_names_its_file(cli, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("md,inc,azi\n0,0,0\n100,190,0\n")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad)
    assert e.value.file == str(bad)
    assert e.value.message.startswith(f"{bad}: line 3")
    # The same rows as a frame: no file.
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(pd.read_csv(bad))
    assert e.value.file is None
    assert e.value.message.startswith("data: line 3")
    # An error of the error model's file names that file, not the survey's.
    model = tmp_path / "m.csv"
    model.write_text("tool_code,code,weighting_function,magnitude,units,propagation\n"
                     "A,DRFR,DREF,0.35,m,R\n")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(STATIONS, error_model=model, tool_code="X", **REF)
    assert e.value.file == str(model)
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad, error_model=model, tool_code="X", **REF)
    assert e.value.file == str(model)
    # And a correct summary's file, that one; given as a list, none.
    summary = tmp_path / "s.json"
    summary.write_text("{")
    well = FIXTURES / "well.csv"
    out = tmp_path / "c.csv"
    cli.run("correct", str(well), "-o", str(out), "--method", "none", "--field-nt", "50000",
            "--dip-deg", "65")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(out, correct_summary=summary, **REF)
    assert e.value.file == str(summary)
    assert "not JSON" in e.value.message
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(out, correct_summary=[{"method": "none"}], **REF)
    assert e.value.file is None
    assert "has no 'group' name" in e.value.message
    # A file that cannot be read at all.
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(tmp_path / "none.csv")
    assert e.value.file == str(tmp_path / "none.csv")


def test_a_survey_message_prints_numbers_compactly(tmp_path):
    bad = tmp_path / "big.csv"
    bad.write_text("md,inc,azi\n1e308,0,0\n1e308,10,0\n")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad)
    assert e.value.message == f"{bad}: line 3, column 'md': duplicate md 1e308 (also line 2); one row per station"


def test_correct_reads_no_file():
    df = pd.DataFrame({"gx": [0.0, 0.0], "gy": [-0.5, -0.5], "gz": [0.8660254, 0.8660254],
                       "bx": [20000.0, 2e299], "by": [0.0, 0.0], "bz": [40000.0, 40000.0]})
    with pytest.raises(magfix.MagfixError) as e:
        magfix.correct(df)
    assert e.value.file is None
    assert (e.value.line, e.value.column) == (3, "bx")
    # No group column: no "(group '')".
    assert e.value.message.startswith("line 3, column 'bx' (field 4): bx = 2e299")


def test_the_constructor_defaults_file_to_none():
    e = magfix.MagfixError("m", line=2)
    assert e.file is None and e.row is None and e.line == 2
    assert magfix.MagfixError("m", file="a.csv").file == "a.csv"
    json.dumps(vars(e))
