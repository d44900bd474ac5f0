"""The options of `magfix correct` in Python: every one of the command's
options has its keyword argument, and each gives the command's result."""

from __future__ import annotations

import inspect
import re
import warnings

import numpy as np
import pandas as pd
import pytest

import magfix
from compare import assert_same_as_cli
from conftest import FIXTURES, read_csv

pytestmark = pytest.mark.filterwarnings("ignore::magfix.MagfixWarning")

REF = {"field_nt": 50000.0, "dip_deg": 65.0}
REF_ARGS = ["--field-nt", "50000", "--dip-deg", "65"]

# Options of the command that are about files, not the correction.
FILE_OPTIONS = {
    "correct": {"output", "summary", "delimiter", "help"},
    "qc": {"format", "fail_on_qc", "delimiter", "help"},
}


def flags(cli, command: str) -> set:
    text = cli.run(command, "--help").stdout
    return {m.replace("-", "_") for m in re.findall(r"^\s+(?:-\w, )?--([a-z0-9-]+)", text, re.M)}


@pytest.mark.parametrize("command,function", [("correct", magfix.correct), ("qc", magfix.qc)])
def test_every_option_of_the_command_is_an_argument(cli, command, function):
    options = flags(cli, command) - FILE_OPTIONS[command]
    assert {"reference_kind", "split_runs", "shared_interference"} <= options
    params = set(inspect.signature(function).parameters)
    assert options - params == set(), f"magfix.{command} lacks {sorted(options - params)}"
    # And the stub and the docstring know them.
    doc = function.__doc__ or ""
    for name in options - {"threads", "group_by"}:
        assert name in doc or name in (magfix.correct.__doc__ or ""), name


def compare(cli, tmp_path, fixture, kwargs, args, method=None):
    path = FIXTURES / fixture if isinstance(fixture, str) else fixture
    df = read_csv(path)
    cli_args = (["--method", method] if method else []) + args
    text, summaries = cli.correct(path, tmp_path, cli_args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        out, py_summaries = magfix.correct(df, **({"method": method} if method else {}), **kwargs)
    assert_same_as_cli(out, text, df)
    assert py_summaries == summaries
    return py_summaries


@pytest.mark.parametrize("kwargs,args", [
    ({"reference_kind": "exact"}, ["--reference-kind", "exact"]),
    ({"reference_kind": "ifr1"}, ["--reference-kind", "ifr1"]),
    ({"reference_sigma_nt": 40.0, "reference_dip_sigma_deg": 0.05},
     ["--reference-sigma-nt", "40", "--reference-dip-sigma-deg", "0.05"]),
])
def test_reference_uncertainty_as_the_cli(cli, tmp_path, kwargs, args):
    s = compare(cli, tmp_path, "well.csv", dict(REF, **kwargs), REF_ARGS + args, method="msa")
    default = magfix.qc(read_csv(FIXTURES / "well.csv"), method="msa", **REF)
    # The option changes the MSA's reference correction (not a no-op).
    assert [g.get("msa") for g in s] != [g.get("msa") for g in default]


def test_reference_uncertainty_refusals_name_the_argument():
    df = read_csv(FIXTURES / "well.csv")
    with pytest.raises(ValueError, match="^reference_sigma_nt and reference_dip_sigma_deg do not go with reference_kind='exact'"):
        magfix.correct(df, reference_kind="exact", reference_sigma_nt=10.0, **REF)
    with pytest.raises(ValueError, match="^reference_kind: unknown reference kind 'good'"):
        magfix.correct(df, reference_kind="good", **REF)
    with pytest.raises(ValueError, match="^reference_dip_sigma_deg: "):
        magfix.correct(df, reference_dip_sigma_deg=11.0, **REF)
    with pytest.raises(TypeError, match="^split_runs: expected True or False"):
        magfix.correct(df, split_runs="yes", **REF)


def test_shared_interference_as_the_cli(cli, tmp_path):
    s = compare(cli, tmp_path, "rotation.csv", dict(REF, shared_interference=True),
                REF_ARGS + ["--shared-interference"])
    assert all(g["shared_interference"] is not None for g in s)
    # Four bearings fitted as one tool: the azimuth is known to < 0.01°.
    assert max(g["azimuth_sigma_deg"] for g in s) < 0.01


def test_shared_interference_refusals(cli, tmp_path):
    df = read_csv(FIXTURES / "rotation.csv")
    with pytest.raises(ValueError, match="^shared_interference is the default method's joint fit.*method='paper'"):
        magfix.correct(df, method="paper", shared_interference=True, **REF)
    with pytest.raises(ValueError, match="^shared_interference fits the interference against the reference field"):
        magfix.correct(df, shared_interference=True)
    # Not rotation tests: refused once read, with the command's words.
    well = FIXTURES / "well.csv"
    p = cli.run("correct", str(well), "-o", str(tmp_path / "o.csv"), *REF_ARGS,
                "--shared-interference", check=False)
    assert p.returncode == 2, p.stderr
    message = p.stderr.split(f"{well}: ", 1)[1].splitlines()[0]
    with pytest.raises(magfix.MagfixError) as e:
        magfix.correct(read_csv(well), shared_interference=True, **REF)
    assert e.value.message == message.replace("(--shared-interference)", "(shared_interference=True)")


def test_drop_noise_as_the_cli(cli, tmp_path):
    path = FIXTURES / "rotation.csv"
    df = read_csv(path)
    text, _ = cli.correct(path, tmp_path, REF_ARGS + ["--drop-noise"])
    out, _ = magfix.correct(df, drop_noise=True, **REF)
    kept = df[~magfix.correct(df, **REF)[0]["noise"].to_numpy()]
    assert 0 < len(out) < len(df)
    assert list(out.index) == list(kept.index)
    assert_same_as_cli(out, text, kept)
    data = {c: df[c].to_numpy() for c in df.columns}
    d, _ = magfix.correct(data, drop_noise=True, **REF)
    np.testing.assert_array_equal(d["azi_deg"], out["azi_deg"].to_numpy())


def test_split_runs_as_the_cli(cli, tmp_path):
    # A well whose axial interference changes by 900 nT at station 150 of
    # 300 (a BHA change inside one run): bz is the axial reading.
    sim = tmp_path / "sim.csv"
    cli.run("simulate", "well", "--stations", "300", "--md-step-m", "10",
            "--build-deg-per-30m", "1", "--max-inc-deg", "75", "--hard-iron-nt", "80,-60,400",
            "--noise-nt", "30", "-o", str(sim))
    df = read_csv(sim).drop(columns=["group", "station"])
    df.loc[df.index[150:], "bz"] += 900.0
    path = tmp_path / "two_runs.csv"
    df.to_csv(path, index=False)
    s = compare(cli, tmp_path, path, dict(REF, split_runs=True), REF_ARGS + ["--split-runs"])
    assert [g["group"] for g in s] == ["#1", "#2"]
    assert s[0]["n_samples"] == 150
    one = compare(cli, tmp_path, path, REF, REF_ARGS)
    assert len(one) == 1
    # The warning suggesting the split names the argument in Python (the
    # summary keeps the command's text).
    p = cli.run("correct", str(path), "-o", str(tmp_path / "o.csv"), *REF_ARGS)
    expected = [l[len("magfix: warning: "):] for l in p.stderr.splitlines()
                if l.startswith("magfix: warning: ")]
    assert any("--split-runs" in w for w in expected)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        magfix.correct(read_csv(path), **REF)
    got = [str(w.message) for w in caught if issubclass(w.category, magfix.MagfixWarning)]
    assert got == [w.replace("--split-runs", "split_runs") for w in expected]


def test_warnings_as_the_cli_prints_them_on_rotation(cli, tmp_path):
    path = FIXTURES / "rotation.csv"
    p = cli.run("correct", str(path), "-o", str(tmp_path / "o.csv"), *REF_ARGS)
    expected = [l[len("magfix: warning: "):] for l in p.stderr.splitlines()
                if l.startswith("magfix: warning: ")]
    assert expected
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        magfix.correct(read_csv(path), **REF)
    got = [str(w.message) for w in caught if issubclass(w.category, magfix.MagfixWarning)]
    assert got == expected


def test_the_warnings_comparing_groups_as_the_cli(cli, tmp_path):
    # One tool at ten bearings, two of them where the x-y scale is not
    # observable (inclination 70°, dip 45.2°): those two are told that the
    # other eight agree, and to fit them together (the CLI names its flag,
    # Python its argument).
    sim = tmp_path / "bench.csv"
    cli.run("simulate", "rotation", "--field-nt", "50050", "--dip-deg", "45.2", "--inc-deg", "70",
            "--azimuths-deg", "30,60,120,150,210,240,300,330,68.8,291.2",
            "--hard-iron-nt", "420,-310,1150", "--soft-iron-scale", "1.03,1.03",
            "--soft-iron-cross", "0.005", "--spike-fraction", "0", "--bursts", "0",
            "--samples-per-station", "4", "--seed", "7", "-o", str(sim))
    args = ["--field-nt", "50050", "--dip-deg", "45.2"]
    p = cli.run("correct", str(sim), "-o", str(tmp_path / "o.csv"), *args)
    expected = [l[len("magfix: warning: "):] for l in p.stderr.splitlines()
                if l.startswith("magfix: warning: ")]
    suggested = [w for w in expected if w.endswith("(--shared-interference)")]
    assert [w.split("'")[1] for w in suggested] == ["azi68.8", "azi291.2"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out, summaries = magfix.correct(read_csv(sim), field_nt=50050.0, dip_deg=45.2)
    got = [str(w.message) for w in caught if issubclass(w.category, magfix.MagfixWarning)]
    assert got == [w.replace("(--shared-interference)", "(shared_interference=True)") for w in expected]
    _, cli_summaries = cli.correct(sim, tmp_path, args)
    assert summaries == cli_summaries
