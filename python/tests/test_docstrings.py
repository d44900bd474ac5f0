"""The examples in the package's docstrings run and give what they say."""

from __future__ import annotations

import doctest
import warnings

import magfix
from conftest import REPO


def test_docstring_examples(monkeypatch):
    monkeypatch.chdir(REPO)  # the examples read fixtures/ by relative path
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        r = doctest.testmod(magfix, optionflags=doctest.ELLIPSIS)
    # correct, qc, reference, simulate, survey.
    assert r.attempted >= 10, r
    assert r.failed == 0, r
