"""magfix.survey against `magfix survey` on the same input and options."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import magfix
from compare import read_cli_csv
from conftest import FIXTURES, read_csv

STATIONS = FIXTURES / "volve" / "F-4_stations.csv"
WITSML = FIXTURES / "volve" / "NO_15-9-F-4_trajectory.xml"
REF = {"field_nt": 50000.0, "dip_deg": 72.0, "declination_deg": 4.0}
REF_ARGS = ["--field-nt", "50000", "--dip-deg", "72", "--declination-deg", "4"]

# Decimals of the command's columns (crates/cli/src/survey): lengths 4,
# angles and dogleg 6, covariances 6.
DEG = {"inc_deg", "azi_deg", "dls_deg_30m", "dls_deg_100ft", "ellipse_azi_deg"}
COV = {"cov_nn", "cov_ee", "cov_vv", "cov_ne", "cov_nv", "cov_ev"}


def decimals(column: str) -> int:
    return 6 if column in DEG or column in COV else 4


def printed(values, d: int, angle: bool) -> list:
    out = []
    for v in np.asarray(values, dtype=float):
        t = f"{v:.{d}f}"
        if angle and float(t) >= 360.0:
            t = f"{v - 360.0:.{d}f}"
        out.append(t)
    return out


def assert_same_as_cli(frame: pd.DataFrame, text: str) -> None:
    cli = read_cli_csv(text)
    assert list(frame.columns) == list(cli.columns)
    assert len(frame) == len(cli) > 1
    for c in cli.columns:
        if frame[c].dtype == np.float64:
            assert printed(frame[c], decimals(c), c == "azi_deg") == list(cli[c]), c
        else:
            assert [str(v) for v in frame[c]] == list(cli[c]), c


def cli_survey(cli, tmp_path, path, args) -> tuple:
    out, summary = tmp_path / "sv.csv", tmp_path / "sv.json"
    cli.run("survey", str(path), "-o", str(out), "--summary", str(summary), *args)
    return out.read_text(), json.loads(summary.read_text())


CASES = [
    (STATIONS, {}, []),
    (STATIONS, dict(REF, vs_azimuth_deg=30.0, tie_on=(0.0, 0.0, 1.0, 2.0)),
     REF_ARGS + ["--vs-azimuth-deg", "30", "--tie-on", "0,0,1,2"]),
    (STATIONS, dict(REF, tool_code="MWD+IFR1+AX", md_unit="ft", sigma=3.0, azi_ref="magnetic",
                    gravity_mps2=9.81),
     REF_ARGS + ["--tool-code", "MWD+IFR1+AX", "--md-unit", "ft", "--sigma", "3",
                 "--azi-ref", "magnetic", "--gravity-mps2", "9.81"]),
    (WITSML, {"lat": 58.4, "lon": 1.9, "date": "2010-05-01", "tool_code": "MWD+SRGM"},
     ["--lat", "58.4", "--lon", "1.9", "--date", "2010-05-01", "--tool-code", "MWD+SRGM"]),
    (WITSML, {}, []),
]


@pytest.mark.parametrize("path,kwargs,args", CASES)
def test_equals_the_cli(cli, tmp_path, path, kwargs, args):
    text, summaries = cli_survey(cli, tmp_path, path, args)
    out, py_summaries = magfix.survey(path, **kwargs)
    assert_same_as_cli(out, text)
    assert py_summaries == summaries
    if path.suffix == ".csv":
        # A frame of the file: the same.
        frame, s = magfix.survey(read_csv(path), **kwargs)
        pd.testing.assert_frame_equal(frame, out, check_exact=True)
        assert s == summaries


def test_a_correct_output_with_its_summary_as_the_cli(cli, tmp_path):
    # The CLI's correct output read back: the same survey to the last digit.
    well = FIXTURES / "well.csv"
    ref = {"field_nt": 50000.0, "dip_deg": 65.0, "declination_deg": 2.0}
    ref_args = ["--field-nt", "50000", "--dip-deg", "65", "--declination-deg", "2"]
    corrected, summary = tmp_path / "c.csv", tmp_path / "cs.json"
    cli.run("correct", str(well), "--method", "msa", *ref_args, "-o", str(corrected),
            "--summary", str(summary))
    text, summaries = cli_survey(cli, tmp_path, corrected,
                                 ref_args + ["--correct-summary", str(summary)])
    cli_frame = read_csv(corrected)
    out, py_summaries = magfix.survey(cli_frame, correct_summary=summary, **ref)
    assert_same_as_cli(out, text)
    assert "shift" in out.columns and out["tool_code"].iloc[-1] == "MWD+IFR1+MS"
    # The summaries name the input's lines: the same for a frame.
    assert py_summaries == summaries
    # From magfix.correct's frame and summaries (unrounded azimuths): the
    # positions agree with the CLI's to its printed 0.1 mm, within a unit.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        frame, s = magfix.correct(read_csv(well), method="msa", **ref)
    out2, s2 = magfix.survey(frame, correct_summary=s, **ref)
    cli_out = pd.read_csv(tmp_path / "sv.csv")
    for c in ["tvd", "north", "east", "tvd_raw", "north_raw", "east_raw", "sigma_h"]:
        np.testing.assert_allclose(out2[c], cli_out[c], rtol=0, atol=2e-4, err_msg=c)
    assert s2[0]["tool_code"] == summaries[0]["tool_code"]


def test_errors_are_the_commands(cli, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("md,inc,azi\n0,0,0\n100,190,0\n")
    p = cli.run("survey", str(bad), check=False)
    assert p.returncode == 1
    message = p.stderr.strip().removeprefix("magfix: error: ")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad)
    assert e.value.message == message
    assert (e.value.line, e.value.row, e.value.column) == (3, 1, "inc")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(pd.read_csv(bad))
    assert e.value.message == message.replace(str(bad), "data")
    assert (e.value.line, e.value.row, e.value.column) == (3, 1, "inc")
    with pytest.raises(ValueError, match="^tool_code MWD: unknown tool code 'MWD'"):
        magfix.survey(STATIONS, tool_code="MWD", **REF)
    # The command's words, with the arguments for its flags.
    with pytest.raises(ValueError, match=r"^tool_code needs the reference field .*: give field_nt F "
                                         r"dip_deg D declination_deg δ, or lat lon date; or "
                                         r"tool_code none for positions only$"):
        magfix.survey(STATIONS, tool_code="MWD+SRGM")
    with pytest.raises(ValueError, match=r"^sigma: "):
        magfix.survey(STATIONS, sigma=0.0)
    with pytest.raises(ValueError, match=r"^tie_on: expected 4 numbers"):
        magfix.survey(STATIONS, tie_on=(1.0, 2.0))
    with pytest.raises(ValueError, match=r"^md_unit: unknown length unit 'yd'"):
        magfix.survey(STATIONS, md_unit="yd")
    with pytest.raises(TypeError, match=r"^sigma: expected a number"):
        magfix.survey(STATIONS, sigma="2")


def test_error_places_come_from_the_error(tmp_path):
    # The line and column are the error's data, not read back from its
    # message: a WITSML problem names the element as the column (the
    # message's "column 46" is a character position), and a file whose
    # name looks like a place does not confuse it.
    xml = tmp_path / "w.xml"
    xml.write_text(
        '<?xml version="1.0"?>\n<trajectorys><trajectory uid="t">\n'
        '<trajectoryStation uid="s"><md uom="m">1</md><incl uom="deg">1</incl>'
        '<azi uom="rad">0</azi></trajectoryStation>\n</trajectory></trajectorys>\n'
    )
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(xml)
    assert (e.value.line, e.value.column) == (3, "incl")
    assert "line 3, column 46, element <incl>" in e.value.message
    odd = tmp_path / "x: line 9, column q"
    odd.write_text("md,inc,azi\n0,0,0\n10,0,0\n5,1,1\n")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(odd)
    assert (e.value.line, e.value.row, e.value.column) == (4, 2, "md")
    # An error of the error model's file is not a place of the data.
    model = tmp_path / "m.csv"
    model.write_text("tool_code,code,weighting_function,magnitude,units,propagation\n"
                     "A,DRFR,DREF,0.35,m,R\n")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(STATIONS, error_model=model, tool_code="X", **REF)
    assert e.value.message.startswith("error_model ")
    assert (e.value.line, e.value.row, e.value.column) == (None, None, None)


FRAME_CASES = {
    "inclination out of range": pd.DataFrame({"md": [0.0, 100.0], "inc": [0.0, 190.0], "azi": [0.0, 1.0]}),
    "md decreasing": pd.DataFrame({"md": [0.0, 100.0, 90.0], "inc": [0.0, 10.0, 10.0], "azi": [0.0, 0.0, 0.0]}),
    "duplicate md": pd.DataFrame({"MD": [0, 0], "Inc": [0, 1], "Azi": [0, 1]}),
    "empty cell": pd.DataFrame({"md": [0.0, 100.0], "inc": [0.0, np.nan], "azi": [0.0, 1.0]}),
    "infinite cell": pd.DataFrame({"md": [0.0, np.inf], "inc": [0.0, 1.0], "azi": [0.0, 1.0]}),
    "text cell": pd.DataFrame({"md": [0.0, 100.0], "inc": ["0", "x"], "azi": [0.0, 1.0]}),
    "missing column": pd.DataFrame({"md": [0.0], "inc": [0.0]}),
    "no rows": pd.DataFrame({"md": [], "inc": [], "azi": []}),
    "duplicate name": pd.DataFrame([[0.0, 0.0, 0.0, 0.0]], columns=["md", "MD", "inc", "azi"]),
    "group md decreasing": pd.DataFrame({"well": ["A", "B", "A", "B"], "md": [0, 5, 3, 4],
                                         "inc": [0, 1, 1, 1], "azi": [0, 2, 1, 1]}),
}


@pytest.mark.parametrize("case", sorted(FRAME_CASES))
def test_a_frame_is_refused_as_its_csv(cli, tmp_path, case, monkeypatch):
    # The frame's columns are read directly (no CSV text in between), with
    # the messages and places the command gives the frame's CSV.
    df = FRAME_CASES[case]
    path = tmp_path / "f.csv"
    df.to_csv(path, index=False)
    args = ["--group-by", "well"] if "well" in df.columns else []
    p = cli.run("survey", str(path), *args, check=False)
    assert p.returncode == 1, p.stderr
    message = p.stderr.strip().removeprefix("magfix: error: ").replace(str(path), "data")
    with pytest.raises(magfix.MagfixError) as file_error:
        magfix.survey(path, group_by="well" if args else None)

    def no_csv(*a, **k):
        raise AssertionError("the frame went through CSV text")

    monkeypatch.setattr(pd.DataFrame, "to_csv", no_csv)
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(df, group_by="well" if args else None)
    f = file_error.value
    # The command's words, with the arguments for its flags.
    python_words = re.sub(r"--([a-z][a-z0-9-]*)", lambda m: m.group(1).replace("-", "_"), message)
    assert e.value.message == f.message.replace(str(path), "data") == python_words
    assert (e.value.line, e.value.row, e.value.column) == (f.line, f.row, f.column)


def test_a_correct_frame_reads_its_flags_as_the_csv(tmp_path):
    # A correct output's noise column is boolean in the frame and
    # true/false in its CSV: the same survey either way, and a bad cell is
    # refused with the command's words.
    well = FIXTURES / "well.csv"
    ref = {"field_nt": 50000.0, "dip_deg": 65.0, "declination_deg": 2.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        frame, s = magfix.correct(read_csv(well), method="msa", **ref)
    # Two readings screened out, so the flag decides something.
    frame.loc[frame.index[[4, 40]], "noise"] = True
    assert frame["noise"].dtype == bool
    path = tmp_path / "c.csv"
    frame.to_csv(path, index=False)
    a, sa = magfix.survey(frame, correct_summary=s, **ref)
    b, sb = magfix.survey(pd.read_csv(path), correct_summary=s, **ref)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert sa == sb
    assert sum(g["readings_excluded"] for g in sa) == 2
    bad = frame.astype({"noise": object})
    bad.loc[bad.index[3], "noise"] = "maybe"
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad, correct_summary=s, **ref)
    assert e.value.message == "data: line 5, column 'noise': 'maybe' is neither true nor false"
    assert (e.value.line, e.value.row, e.value.column) == (5, 3, "noise")


def test_names_holding_dashes_are_not_taken_for_flags(cli, tmp_path):
    # The messages name the command's flags as this package's arguments;
    # a file, group or column name holding "--" stays as it is.
    d = tmp_path / "run--b"
    d.mkdir()
    bad = d / "s--x.csv"
    bad.write_text("well--a,md,inc,azi\nw--1,0,0,0\nw--1,10,0,0\n")
    p = cli.run("survey", str(bad), "--group-by", "well--a", "--tie-on", "5,0,0,0", check=False)
    message = p.stderr.strip().removeprefix("magfix: error: ")
    assert "run--b/s--x.csv: line 2, column md (group 'w--1'): station 0" in message
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad, group_by="well--a", tie_on=(5, 0, 0, 0))
    assert e.value.message == message
    assert (e.value.line, e.value.column) == (2, "md")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(d / "none--y.csv")
    assert "run--b/none--y.csv" in e.value.message
    # A refused header names its option as the argument, the header as is.
    bad.write_text("depth--m,inc,azi\n0,0,0\n")
    with pytest.raises(magfix.MagfixError) as e:
        magfix.survey(bad)
    assert e.value.message.endswith("no column 'md' (or name it with md_column); the header has: depth--m, inc, azi")
