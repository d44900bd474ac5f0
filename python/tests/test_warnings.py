"""Warnings that name an option: the option is data of the warning, each
front end spells it (the command's flag, this package's keyword), and a
sentence is never rewritten as text."""

from __future__ import annotations

import inspect
import json
import re
import warnings

import pandas as pd
import pytest

import magfix
from magfix import _magfix
from conftest import FIXTURES, read_csv


def test_every_option_a_warning_names_has_both_spellings(cli):
    options = _magfix.WARNING_OPTIONS
    assert {field for field, _, _ in options} == {"split_runs", "shared_interference"}
    help_text = cli.run("correct", "--help").stdout
    flags = set(re.findall(r"^\s+(?:-\w, )?(--[a-z0-9-]+)", help_text, re.M))
    keywords = set(inspect.signature(magfix.correct).parameters)
    for field, flag, keyword in options:
        assert flag in flags, f"{field}: {flag} is not an option of magfix correct"
        assert keyword in keywords, f"{field}: {keyword} is not an argument of magfix.correct"
        assert (flag, keyword) != (field, field)


def caught(data, **kw):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always", magfix.MagfixWarning)
        out = magfix.correct(data, **kw)
    return out, [str(x.message) for x in w if x.category is magfix.MagfixWarning]


def test_a_bha_change_names_split_runs_in_each_front_ends_words(cli, tmp_path):
    # Two runs' readings without their group column: one group whose axial
    # interference changes halfway.
    frame, _, _ = magfix.simulate("well", seed=5, runs=2, hard_iron_random=True, stations=200)
    one = frame.drop(columns=["group"])
    ref = {"field_nt": 50000.0, "dip_deg": 65.0}
    (_, summaries), said = caught(one, **ref)
    change = [m for m in said if "the axial interference changes" in m]
    assert len(change) == 1 and "split_runs corrects the parts" in change[0]
    assert "--" not in change[0]
    # The summaries are the command's: its flag, as in its --summary JSON.
    path = tmp_path / "one.csv"
    one.to_csv(path, index=False)
    p = cli.run("correct", str(path), "--field-nt", "50000", "--dip-deg", "65",
                "--summary", str(tmp_path / "s.json"), "-o", str(tmp_path / "o.csv"))
    assert summaries == json.loads((tmp_path / "s.json").read_text())
    assert any("--split-runs corrects the parts" in w for w in summaries[0]["warnings"])
    cli_lines = [l.removeprefix("magfix: warning: ") for l in p.stderr.splitlines()]
    assert change[0].replace("split_runs", "--split-runs") in cli_lines
    (_, split), said = caught(one, split_runs=True, **ref)
    assert [s["group"] for s in split] == ["#1", "#2"]
    assert any(m.startswith("group '#1': run 1 of 2 of group '' (split by split_runs)") for m in said)


def test_a_group_name_is_not_taken_for_a_flag():
    # The old binding rewrote every `--x` of the sentence, group names
    # included ('tool--x' became 'toolx').
    frame, _, _ = magfix.simulate("well", seed=5, runs=2, hard_iron_random=True, stations=200)
    frame["group"] = "tool--x"
    (_, summaries), said = caught(frame, field_nt=50000.0, dip_deg=65.0)
    assert summaries[0]["group"] == "tool--x"
    assert said and all(m.startswith("group 'tool--x': ") for m in said), said[:2]
