"""magfix.simulate against `magfix simulate` with the same options."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pandas as pd
import pytest

import magfix
from compare import read_cli_csv

# Decimals of the command's CSVs (crates/cli/src/simulate.rs).
READINGS = {"gx": 7, "gy": 7, "gz": 7, "bx": 3, "by": 3, "bz": 3, "md": 3}
TRUTH = {"md": 3, "inc_deg": 6, "azi_deg": 6, "gtf_deg": 6, "azi_noise_only_deg": 6,
         "offset_x_nt": 3, "offset_y_nt": 3, "offset_z_nt": 3}
ANGLES = {"azi_deg", "gtf_deg", "azi_noise_only_deg"}


def printed(values, decimals: int, angle: bool) -> list:
    """Each value as the command prints it (empty for NaN; an angle that
    rounds to 360 is 0)."""
    out = []
    for v in np.asarray(values, dtype=float):
        if np.isnan(v):
            out.append("")
            continue
        t = f"{v:.{decimals}f}"
        if angle and float(t) >= 360.0:
            t = f"{v - 360.0:.{decimals}f}"
        out.append(t)
    return out


def assert_frame_is_the_csv(frame: pd.DataFrame, text: str, decimals: dict) -> None:
    cli = read_cli_csv(text)
    assert list(frame.columns) == list(cli.columns)
    assert len(frame) == len(cli)
    for c in cli.columns:
        if c in decimals:
            assert printed(frame[c], decimals[c], c in ANGLES) == list(cli[c]), c
        elif c == "outlier":
            assert [str(v).lower() for v in frame[c]] == list(cli[c])
        else:
            assert [str(v) for v in frame[c]] == list(cli[c]), c


def cli_simulate(cli, tmp_path, kind: str, args: list) -> tuple:
    out, truth, params = (tmp_path / f"{n}.{e}" for n, e in
                          [("o", "csv"), ("t", "csv"), ("p", "json")])
    cli.run("simulate", kind, *args, "-o", str(out), "--truth", str(truth),
            "--params", str(params))
    return out.read_text(), truth.read_text(), json.loads(params.read_text())


CASES = [
    ("rotation", {}, []),
    ("rotation", dict(seed=9, azimuths_deg=[45.5, 200], inc_deg=62.5, toolface_step_deg=10,
                      samples_per_station=3, hard_iron_random=True, hard_iron_radial_max_nt=150,
                      hard_iron_axial_range_nt=(-400, 900), g_unit="mps2", noise_nt=10,
                      spike_fraction=0.02, bursts=2, burst_len=4, earth_field_nt=(100, -50, 20),
                      earth_field_frame="ned", field_nt=48000, dip_deg=-30),
     ["--seed", "9", "--azimuths-deg", "45.5,200", "--inc-deg", "62.5", "--toolface-step-deg", "10",
      "--samples-per-station", "3", "--hard-iron-random", "--hard-iron-radial-max-nt", "150",
      "--hard-iron-axial-range-nt", "-400,900", "--g-unit", "mps2", "--noise-nt", "10",
      "--spike-fraction", "0.02", "--bursts", "2", "--burst-len", "4",
      "--earth-field-nt", "100,-50,20", "--earth-field-frame", "ned", "--field-nt", "48000",
      "--dip-deg", "-30"]),
    ("well", {}, []),
    ("well", dict(seed=4, stations=60, runs=3, md_start_m=100, md_step_m=15, start_inc_deg=5,
                  build_deg_per_30m=3, max_inc_deg=88, start_azi_deg=350, turn_deg_per_30m=-1,
                  disturbed_stations=5, disturbed_start=50, disturbed_ned_nt=(-100, 200, 30),
                  hard_iron_nt=(10, 20, -300), soft_iron_scale=(1.0, 1.02), soft_iron_cross=0,
                  noise_g=0.001, spike_fraction=0.1, spike_nt=(100, 200)),
     ["--seed", "4", "--stations", "60", "--runs", "3", "--md-start-m", "100", "--md-step-m", "15",
      "--start-inc-deg", "5", "--build-deg-per-30m", "3", "--max-inc-deg", "88",
      "--start-azi-deg", "350", "--turn-deg-per-30m", "-1", "--disturbed-stations", "5",
      "--disturbed-start", "50", "--disturbed-ned-nt", "-100,200,30", "--hard-iron-nt", "10,20,-300",
      "--soft-iron-scale", "1.0,1.02", "--soft-iron-cross", "0", "--noise-g", "0.001",
      "--spike-fraction", "0.1", "--spike-nt", "100,200"]),
]


@pytest.mark.parametrize("kind,params,args", CASES)
def test_equals_the_cli(cli, tmp_path, kind, params, args):
    text, truth_text, cli_params = cli_simulate(cli, tmp_path, kind, args)
    frame, truth, p = magfix.simulate(kind, **params)
    # G: about 1e-7 g in either unit.
    g = 6 if params.get("g_unit") == "mps2" else 7
    assert_frame_is_the_csv(frame, text, dict(READINGS, gx=g, gy=g, gz=g))
    assert_frame_is_the_csv(truth, truth_text, TRUTH)
    assert p == cli_params
    # Deterministic: the same call gives the same float64s.
    again, _, _ = magfix.simulate(kind, **params)
    pd.testing.assert_frame_equal(frame, again, check_exact=True)


def test_a_simulation_is_corrected_as_its_csv(cli, tmp_path):
    frame, truth, _ = magfix.simulate("rotation", azimuths_deg=[60, 240], samples_per_station=4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        out, summaries = magfix.correct(frame, field_nt=50000, dip_deg=65)
    assert [s["group"] for s in summaries] == ["azi060", "azi240"]
    clean = ~truth["outlier"].to_numpy() & ~out["noise"].to_numpy()
    err = (out["azi_deg"] - truth["azi_noise_only_deg"] + 180) % 360 - 180
    # The correction reaches the noise floor (25 nT noise at 50 000 nT):
    # well inside 0.1° on the clean rows.
    assert np.abs(err[clean]).mean() < 0.1
    d, t, _ = magfix.simulate("rotation", azimuths_deg=[60, 240], samples_per_station=4,
                              as_pandas=False)
    assert isinstance(d, dict) and isinstance(t, dict)
    np.testing.assert_array_equal(d["bx"], frame["bx"].to_numpy())


def test_refusals_name_the_argument(cli, tmp_path):
    with pytest.raises(ValueError, match=r"^inc_deg: .*valid: \(0, 180\) degrees"):
        magfix.simulate("rotation", inc_deg=180)
    with pytest.raises(ValueError, match=r"^azimuths_deg: .*valid: \[0, 360\) degrees"):
        magfix.simulate("rotation", azimuths_deg=[10, 360])
    with pytest.raises(ValueError, match=r"^hard_iron_nt: expected 3 numbers, got 2"):
        magfix.simulate("rotation", hard_iron_nt=(1, 2))
    with pytest.raises(ValueError, match=r"^spike_nt: .*not ordered"):
        magfix.simulate("well", spike_nt=(10, 5))
    with pytest.raises(ValueError, match=r"^hard_iron_nt: cannot be combined with hard_iron_random"):
        magfix.simulate("rotation", hard_iron_nt=(1, 2, 3), hard_iron_random=True)
    with pytest.raises(ValueError, match=r"^earth_field_frame: needs earth_field_nt"):
        magfix.simulate("rotation", earth_field_frame="ned")
    with pytest.raises(ValueError, match=r"^runs 11 exceeds stations 10: each run needs a station"):
        magfix.simulate("well", stations=10, runs=11)
    with pytest.raises(ValueError, match=r"^disturbed_start 8 \+ disturbed_stations 3 exceed stations 10"):
        magfix.simulate("well", stations=10, disturbed_start=8, disturbed_stations=3)
    with pytest.raises(ValueError, match=r"^kind: 'bench' is not 'rotation' or 'well'"):
        magfix.simulate("bench")
    with pytest.raises(TypeError, match=r"got an unexpected keyword argument 'stations'"):
        magfix.simulate("rotation", stations=3)
    with pytest.raises(TypeError, match=r"^seed: expected a whole number, got float"):
        magfix.simulate("well", seed=1.5)
    with pytest.raises(TypeError, match=r"^noise_nt: expected a number, got str"):
        magfix.simulate("well", noise_nt="25")
    # More bursts than fit: the command's refusal, in Python's words.
    p = cli.run("simulate", "well", "--stations", "10", "--bursts", "3", "--burst-len", "4",
                check=False)
    assert p.returncode == 2
    with pytest.raises(ValueError, match=r"^bursts, burst_len: ") as e:
        magfix.simulate("well", stations=10, bursts=3, burst_len=4)
    assert str(e.value).split(": ", 1)[1] in p.stderr
