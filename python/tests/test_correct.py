"""magfix.correct against `magfix correct` on every fixture and method."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

import magfix
from compare import assert_same_as_cli, read_cli_csv
from conftest import FIXTURES, read_csv

REF = {"field_nt": 50000.0, "dip_deg": 65.0}
REF_ARGS = ["--field-nt", "50000", "--dip-deg", "65"]

# (fixture, method, python kwargs, CLI args): every fixture with every
# method; references given, from a model, with declination and
# convergence, and none where the method allows it.
CASES = [
    (fx, m, REF, REF_ARGS)
    for fx in ["rotation.csv", "well.csv"]
    for m in ["auto", "paper", "msa", "short-collar", "none"]
] + [
    ("rotation.csv", "none", {}, []),
    ("well.csv", "none", {}, []),
    ("well.csv", "auto", {}, []),
    ("well.csv", "msa", dict(REF, msa_terms="biases+scales+cross"), REF_ARGS + ["--msa-terms", "biases+scales+cross"]),
    ("rotation.csv", "auto", dict(REF, declination_deg=-4.0, grid_convergence_deg=1.25),
     REF_ARGS + ["--declination-deg", "-4", "--grid-convergence-deg", "1.25"]),
    ("well.csv", "auto", {"lat": 60.0, "lon": 5.0, "date": "2026-06-01"},
     ["--lat", "60", "--lon", "5", "--date", "2026-06-01"]),
    ("rotation.csv", "paper", dict(REF, eps_nt=80.0, min_samples=4),
     REF_ARGS + ["--eps-nt", "80", "--min-samples", "4"]),
    ("rotation.csv", "auto", dict(REF, group_by="station"), REF_ARGS + ["--group-by", "station"]),
]


def read_fixture(name: str) -> pd.DataFrame:
    # round_trip: the same float64 the CLI's reader gives for each cell.
    return read_csv(FIXTURES / name)


@pytest.mark.parametrize("fixture,method,kwargs,args", CASES)
def test_equals_the_cli(cli, tmp_path, fixture, method, kwargs, args):
    path = FIXTURES / fixture
    df = read_fixture(fixture)
    cli_args = ["--method", method, *args]
    p = cli.run("correct", str(path), "-o", str(tmp_path / "o.csv"),
                "--summary", str(tmp_path / "s.json"), *cli_args, check=False)
    if p.returncode != 0:
        # The method refuses these data: the same error, the same words
        # (the hint excepted, which names Python's arguments).
        message = cli.error_message(path, p)
        with pytest.raises(magfix.MagfixError) as e:
            magfix.correct(df, method=method, **kwargs)
        assert e.value.message.split("; give")[0] == message.split("; give")[0]
        return
    text, summaries = cli.correct(path, tmp_path, cli_args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        out, py_summaries = magfix.correct(df, method=method, **kwargs)
    assert_same_as_cli(out, text, df)
    assert py_summaries == summaries


def test_summaries_and_warnings_as_the_cli_prints_them(cli, tmp_path):
    path = FIXTURES / "well.csv"
    p = cli.run("correct", str(path), "-o", str(tmp_path / "o.csv"), "--method", "msa", *REF_ARGS)
    cli_warnings = [l[len("magfix: warning: "):] for l in p.stderr.splitlines()
                    if l.startswith("magfix: warning: ")]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        magfix.correct(read_fixture("well.csv"), method="msa", **REF)
    got = [str(w.message) for w in caught if issubclass(w.category, magfix.MagfixWarning)]
    assert got == cli_warnings


def test_one_row_per_input_row_in_input_order_with_the_index_kept(cli, tmp_path):
    df = read_fixture("rotation.csv")
    # Shuffle the rows (the groups interleave) and give an index of our own.
    shuffled = df.sample(frac=1.0, random_state=3)
    shuffled.index = pd.Index([f"r{i}" for i in range(len(df))], name="id")
    out, summaries = magfix.correct(shuffled, **REF)
    assert list(out.index) == list(shuffled.index)
    # Row for row what the CLI gives for the shuffled file.
    p = tmp_path / "shuffled.csv"
    shuffled.to_csv(p, index=False)
    text, cli_summaries = cli.correct(p, tmp_path, REF_ARGS)
    assert_same_as_cli(out, text, shuffled)
    assert summaries == cli_summaries


def test_input_columns_carried_unchanged_whatever_their_kind():
    df = read_fixture("well.csv")
    df["note"] = [f"n{i}, quoted" if i % 3 else None for i in range(len(df))]
    df["flag"] = np.arange(len(df)) % 2 == 0
    df["when"] = pd.Timestamp("2026-01-01") + pd.to_timedelta(np.arange(len(df)), unit="min")
    before = df.copy()
    out, _ = magfix.correct(df, method="msa", **REF)
    pd.testing.assert_frame_equal(df, before)  # the input is not modified
    pd.testing.assert_frame_equal(out[list(df.columns)], df)
    assert list(out.columns) == list(df.columns) + list(magfix.ADDED_COLUMNS)


def test_threads_do_not_change_the_result():
    df = read_fixture("rotation.csv")
    one, s1 = magfix.correct(df, threads=1, **REF)
    two, s2 = magfix.correct(df, threads=2, **REF)
    pd.testing.assert_frame_equal(one, two, check_exact=True)
    assert s1 == s2


def test_a_dict_of_arrays_gives_a_dict_with_the_same_values():
    df = read_fixture("rotation.csv")
    data = {c: df[c].to_numpy() for c in df.columns}
    out, summaries = magfix.correct(data, **REF)
    assert isinstance(out, dict)
    frame, frame_summaries = magfix.correct(df, **REF)
    assert list(out) == list(frame.columns)
    for c in df.columns:
        assert out[c] is data[c]
    for c in magfix.ADDED_COLUMNS:
        a, b = np.asarray(out[c]), frame[c].to_numpy()
        if a.dtype.kind == "f":
            np.testing.assert_array_equal(a, b)
        else:
            assert list(a) == list(b)
    assert summaries == frame_summaries


def test_text_and_integer_columns_are_read_as_the_cli_reads_cells(cli, tmp_path):
    df = read_fixture("well.csv")
    text = df.copy()
    # The CSV's own text, with spaces around it: parsed as the reader does.
    raw = read_cli_csv((FIXTURES / "well.csv").read_text())
    text["bx"] = [f" {v} " for v in raw["bx"]]
    text["gz"] = raw["gz"].astype(object)
    out_text, s_text = magfix.correct(text, method="msa", **REF)
    out, s = magfix.correct(df, method="msa", **REF)
    np.testing.assert_array_equal(out_text["azi_deg"], out["azi_deg"])
    assert s_text == s
    # Integers are numbers too (a station id, whole-nT readings).
    ints = df.copy()
    ints["bz"] = df["bz"].round().astype(np.int64)
    p = tmp_path / "ints.csv"
    ints.to_csv(p, index=False)
    text_cli, summaries = cli.correct(p, tmp_path, ["--method", "msa", *REF_ARGS])
    out_ints, s_ints = magfix.correct(ints, method="msa", **REF)
    assert_same_as_cli(out_ints, text_cli, ints)
    assert s_ints == summaries


def test_labels_trimmed_and_empty_as_the_cli(cli, tmp_path):
    df = read_fixture("rotation.csv")
    df["group"] = [f" {g} " if i % 2 else g for i, g in enumerate(df["group"])]
    df["station"] = df["station"].astype(float)
    df.loc[df.index[::7], "station"] = np.nan  # empty station cells
    p = tmp_path / "labels.csv"
    df.to_csv(p, index=False)
    text, summaries = cli.correct(p, tmp_path, REF_ARGS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        out, py_summaries = magfix.correct(df, **REF)
    assert [s["group"] for s in py_summaries] == ["azi060", "azi150", "azi240", "azi330"]
    assert py_summaries == summaries
    assert_same_as_cli(out, text, df)


def test_azimuth_sigma_is_stated_by_msa_and_short_collar_only():
    df = read_fixture("well.csv")
    for method, stated in [("msa", True), ("short-collar", True), ("paper", False)]:
        out, summaries = magfix.correct(df, method=method, **REF)
        sigma = out["azi_sigma_deg"].to_numpy(dtype=float)
        has_azi = ~np.isnan(out["azi_deg"].to_numpy(dtype=float))
        assert not np.isinf(sigma).any()
        if not stated:
            assert np.isnan(sigma).all(), method
            continue
        qc = out["qc"].fillna("")
        # No σ where short-collar keeps the raw azimuth or MSA excluded a
        # disturbed station.
        none = (qc.str.contains("short_collar_forbidden") | qc.str.contains("station_excluded")).to_numpy()
        # A σ exactly where the azimuth is defined and corrected.
        np.testing.assert_array_equal(~np.isnan(sigma), has_azi & ~none)
        assert (sigma[~np.isnan(sigma)] > 0).all()
