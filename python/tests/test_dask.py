"""Many wells with Dask: one well per task on a local scheduler, the result
equal to a single call (the README's example runs in test_readme.py)."""

from __future__ import annotations

import threading

import pandas as pd
import pytest

import magfix
from conftest import FIXTURES, read_csv

dd = pytest.importorskip("dask.dataframe")

REF = {"field_nt": 50000.0, "dip_deg": 65.0}

# What each task was given and returned (module level: Dask hashes the
# function it maps by name).
SEEN = []
LOCK = threading.Lock()


def correct_well(well: pd.DataFrame) -> pd.DataFrame:
    out, summaries = magfix.correct(well, threads=1, **REF)
    with LOCK:
        SEEN.append((tuple(well["group"].unique()), len(well), summaries))
    return out


@pytest.mark.parametrize("scheduler", ["threads", "synchronous"])
def test_one_well_per_task_equals_one_call(scheduler):
    df = read_csv(FIXTURES / "rotation.csv")
    wells = dict(tuple(df.groupby("group", sort=False)))
    ddf = dd.from_map(lambda name: wells[name], list(wells))
    assert ddf.npartitions == len(wells) == 4
    meta = correct_well(wells["azi060"]).iloc[:0]
    SEEN.clear()
    corrected = ddf.map_partitions(correct_well, meta=meta).compute(scheduler=scheduler)
    # Each task saw one whole well.
    assert sorted(g for g, _, _ in SEEN) == [(g,) for g in sorted(wells)]
    assert all(n == len(wells[g[0]]) for g, n, _ in SEEN)
    single, summaries = magfix.correct(df, **REF)
    pd.testing.assert_frame_equal(corrected, single, check_exact=True, check_dtype=False)
    by_group = {s[0]["group"]: s[0] for _, _, s in SEEN}
    assert [by_group[s["group"]] for s in summaries] == summaries
