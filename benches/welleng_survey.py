#!/usr/bin/env python3
"""Time welleng on the 20,000-station survey of crates/survey/benches/survey.rs.

Same well (stations every 1 m; vertical to 500 m, build 3 deg/30 m to 60,
turn 75 -> 120 between 4 and 14 km, build to 90 after 8 km), same field
(50 000 nT, dip 72, declination -4, G 9.80665), tool code MWD+SRGM
(= ISCWSA MWD Rev 5.11). Reports the best of N runs of
building the welleng Survey with its error model (minimum curvature + the
covariances), the figure to compare with `mincurv_and_propagate/20000`.

    python3 -m venv /tmp/welleng-venv && /tmp/welleng-venv/bin/pip install welleng
    /tmp/welleng-venv/bin/python benches/welleng_survey.py [n_stations] [runs]
"""
import sys
import time

import numpy as np
import welleng as we


def well(n):
    md = np.arange(n, dtype=float)
    inc = np.clip((md - 500.0) * 0.1, 0.0, 60.0)
    late = md > 8000.0
    inc[late] = np.minimum(60.0 + (md[late] - 8000.0) * 0.01, 90.0)
    azi = 75.0 + 45.0 * np.clip((md - 4000.0) / 10_000.0, 0.0, 1.0)
    return md, inc, azi


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20_000
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    md, inc, azi = well(n)
    header = we.survey.SurveyHeader(
        latitude=60.0, b_total=50_000.0, dip=72.0, declination=-4.0,
        G=9.80665, azi_reference="true", deg=True, depth_unit="meters",
    )
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        s = we.survey.Survey(md=md, inc=inc, azi=azi, header=header,
                             error_model="MWD+SRGM")
        best = min(best, time.perf_counter() - t0)
    cov = np.asarray(s.cov_nev)[-1]
    print(f"welleng {we.__version__}: {n} stations, best of {runs}: {best:.3f} s")
    print("last station cov nn ee vv ne nv ev (m^2): "
          f"{cov[0][0]:.6g} {cov[1][1]:.6g} {cov[2][2]:.6g} {cov[0][1]:.6g} {cov[0][2]:.6g} {cov[1][2]:.6g}")


if __name__ == "__main__":
    main()
