"""Comparing a frame from `magfix.correct` with the CSV `magfix correct`
wrote, at the CSV's printed precision."""

from __future__ import annotations

import io
import math

import numpy as np
import pandas as pd

# Decimals the CLI prints (crates/cli/src/output: degrees 6, nT 3, G 6).
DECIMALS = {
    "inc_deg": 6, "azi_raw_deg": 6, "azi_deg": 6, "azi_true_deg": 6, "azi_grid_deg": 6, "azi_sigma_deg": 6,
    "gtf_deg": 6, "bx_corr": 3, "by_corr": 3, "bz_corr": 3, "g_total": 6, "b_total": 3,
    "dip_deg": 6,
}
# Angles in [0, 360): a value that rounds up to 360 is printed as 0.
CIRCULAR = {"azi_raw_deg", "azi_deg", "azi_true_deg", "azi_grid_deg", "gtf_deg"}


def read_cli_csv(text: str) -> pd.DataFrame:
    """The CLI's CSV, every cell as its text ("" when empty)."""
    return pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)


def assert_same_as_cli(frame: pd.DataFrame, cli_text: str, input_frame: pd.DataFrame) -> None:
    """`frame` (from magfix.correct) holds the input unchanged and, in every
    added column, the value the CLI printed, to its printed digits."""
    cli = read_cli_csv(cli_text)
    assert len(frame) == len(cli) == len(input_frame)
    assert list(frame.columns) == list(cli.columns)
    # Input columns: the input itself, unchanged.
    pd.testing.assert_frame_equal(frame[list(input_frame.columns)], input_frame)
    for col, dec in DECIMALS.items():
        got = frame[col].to_numpy(dtype=float)
        text = cli[col].to_numpy()
        empty = text == ""
        assert np.array_equal(np.isnan(got), empty), f"{col}: empty cells differ"
        want = np.array([float(t) for t in text[~empty]])
        diff = np.abs(got[~empty] - want)
        if col in CIRCULAR:
            diff = np.minimum(diff, 360.0 - diff)
        # Printed to `dec` decimals: within half a unit of the last digit
        # (plus the float error of the printed value itself).
        tol = 0.5 * 10.0 ** (-dec) * (1 + 1e-9) + 1e-12 * np.abs(want)
        bad = np.flatnonzero(diff > tol)
        assert bad.size == 0, (
            f"{col}: row {bad[0]}: {got[~empty][bad[0]]!r} vs the CLI's {text[~empty][bad[0]]}"
        )
    assert frame["noise"].dtype == bool
    assert list(np.where(frame["noise"], "true", "false")) == list(cli["noise"])
    cl = frame["cluster"].to_numpy(dtype=float)
    assert [("" if math.isnan(c) else str(int(c))) for c in cl] == list(cli["cluster"])
    assert [("" if q is None or (isinstance(q, float) and math.isnan(q)) else q)
            for q in frame["qc"]] == list(cli["qc"])
