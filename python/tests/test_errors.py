"""Errors: bad data as MagfixError with the CLI's message, row and column;
bad arguments as TypeError/ValueError naming the argument."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import magfix
from conftest import FIXTURES, read_csv

REF = {"field_nt": 50000.0, "dip_deg": 65.0}


def well() -> pd.DataFrame:
    return read_csv(FIXTURES / "well.csv")


def cli_message(cli, tmp_path, df, *args):
    """What `magfix correct` says about `df` written as CSV."""
    path = tmp_path / "bad.csv"
    df.to_csv(path, index=False)
    p = cli.run("correct", str(path), "-o", str(tmp_path / "out.csv"), *args, check=False)
    return cli.error_message(path, p)


def raised(df, **kwargs) -> magfix.MagfixError:
    with pytest.raises(magfix.MagfixError) as e:
        magfix.correct(df, **kwargs)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == e.value.message
    return e.value


def test_text_that_is_not_a_number_names_row_line_and_column(cli, tmp_path):
    df = well()
    df["by"] = df["by"].astype(object)
    df.loc[7, "by"] = "12x"
    e = raised(df, method="msa", **REF)
    assert (e.row, e.line, e.column) == (7, 9, "by")
    assert e.message == cli_message(cli, tmp_path, df, "--method", "msa", "--field-nt", "50000", "--dip-deg", "65")
    assert "line 9, column 'by'" in e.message


def test_nan_is_an_empty_cell_and_inf_is_not_finite(cli, tmp_path):
    for value, what in [(np.nan, "empty cell"), (np.inf, "'inf' is not a finite number")]:
        df = well()
        df.loc[3, "bz"] = value
        e = raised(df, method="none")
        assert (e.row, e.column) == (3, "bz")
        assert what in e.message
        assert e.message == cli_message(cli, tmp_path, df, "--method", "none")


def test_an_all_zero_reading_names_its_three_columns(cli, tmp_path):
    df = well()
    df.loc[5, ["gx", "gy", "gz"]] = 0.0
    e = raised(df, method="none")
    assert (e.row, e.line, e.column) == (5, 7, "gx, gy, gz")
    assert e.message == cli_message(cli, tmp_path, df, "--method", "none")


def test_a_reading_out_of_physical_range_names_the_column(cli, tmp_path):
    df = well()
    df.loc[2, "bx"] = 2e6  # beyond what a magnetometer reads (nT)
    e = raised(df, method="none")
    assert (e.row, e.column) == (2, "bx")
    assert e.message == cli_message(cli, tmp_path, df, "--method", "none")


def test_header_errors_name_the_column_on_line_1(cli, tmp_path):
    df = well().drop(columns=["bz"])
    e = raised(df)
    assert (e.row, e.line, e.column) == (None, 1, "bz")
    assert e.message == cli_message(cli, tmp_path, df)
    dup = well()
    dup["GX"] = dup["gx"]
    e = raised(dup)
    assert (e.line, e.column) == (1, "gx")
    assert e.message == cli_message(cli, tmp_path, dup)


def test_an_input_column_named_like_an_added_one_is_refused_by_correct_not_qc(cli, tmp_path):
    df = well()
    df["Noise"] = 1
    e = raised(df, method="none")
    assert (e.line, e.column) == (1, "Noise")
    assert e.message == cli_message(cli, tmp_path, df, "--method", "none")
    assert magfix.qc(df, method="none")[0]["n_samples"] == len(df)


def test_a_refusal_says_what_to_give_in_python_words(cli, tmp_path):
    rot = read_csv(FIXTURES / "rotation.csv")
    e = raised(rot, method="paper")
    cli_says = cli_message(cli, tmp_path, rot, "--method", "paper")
    assert "--field-nt" in cli_says and "--field-nt" not in e.message
    assert "field_nt=" in e.message
    assert e.message.split("; give")[0] == cli_says.split("; give")[0]


def test_the_group_by_column_must_exist():
    e = raised(well(), group_by="well")
    assert (e.line, e.column) == (1, "well")


def test_magfix_error_pickles_with_its_attributes():
    import pickle
    df = well()
    df.loc[4, "gx"] = np.nan
    e = pickle.loads(pickle.dumps(raised(df)))
    assert (type(e), e.row, e.line, e.column) == (magfix.MagfixError, 4, 6, "gx")


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        ({"field_nt": 1e9, "dip_deg": 65}, ValueError, "field_nt"),
        ({"field_nt": 50000, "dip_deg": 95}, ValueError, "dip_deg"),
        ({"field_nt": "strong", "dip_deg": 65}, TypeError, "field_nt"),
        ({"method": "best"}, ValueError, "method"),
        ({"method": "msa"}, ValueError, "method"),
        ({"threads": 0}, ValueError, "threads"),
        ({"threads": 1.5}, TypeError, "threads"),
        ({"min_samples": -1}, ValueError, "min_samples"),
        ({"eps_nt": 0.0}, ValueError, "eps_nt"),
        ({"eps_nt": "big"}, ValueError, "eps_nt"),
        ({"g_unit": "furlong"}, ValueError, "g_unit"),
        ({"b_unit": "tesla"}, ValueError, "b_unit"),
        ({"msa_terms": "everything", **REF}, ValueError, "msa_terms"),
        ({"axes": "x,x,z"}, ValueError, "axes"),
        ({"axes": "y,x,z", "g_axes": "x,y,z"}, ValueError, "axes"),
        ({"lat": 60, "lon": 5, "date": "2031-01-01"}, ValueError, "date"),
        ({"lat": 60, "lon": 5, "date": "2026-06-01", "model": "igrf14x"}, ValueError, "model"),
        ({"lat": 60, "lon": 5, "date": "01/06/2026"}, ValueError, "date"),
        ({"lat": 60, "lon": 5, "date": 20260601}, TypeError, "date"),
        ({"lat": 60, "date": "2026-06-01"}, ValueError, "lat, lon and date"),
        ({"declination_deg": 2.0}, ValueError, "declination_deg"),
        ({"group_by": 3}, TypeError, "group_by"),
    ],
)
def test_bad_arguments_are_named(kwargs, exc, name):
    with pytest.raises(exc) as e:
        magfix.correct(well(), **kwargs)
    assert not isinstance(e.value, magfix.MagfixError)
    assert name in str(e.value)


def test_bad_data_argument():
    with pytest.raises(TypeError, match="data"):
        magfix.correct([[0, 0, 1, 1, 2, 3]])
    with pytest.raises(TypeError, match="column names"):
        magfix.correct(pd.DataFrame(np.ones((2, 6))))
    with pytest.raises(ValueError, match="rows"):
        magfix.correct({c: np.ones(3 if c != "bz" else 2) for c in ["gx", "gy", "gz", "bx", "by", "bz"]})
