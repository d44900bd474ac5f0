#!/usr/bin/env python3
"""What a user would otherwise write: the source paper's method in pandas /
scikit-learn / NumPy / SciPy, per group:

  DBSCAN on (Bx, By) -> Halir-Flusser ellipse fit on the non-noise samples ->
  map the ellipse to a centred circle of the same area -> single-axis MSA
  (bounded scalar minimisation of V(dBz) = mean[(Bv - Bv_ref)^2 + (Bh - Bh_ref)^2])
  -> inclination, azimuth, toolface, |B|, dip -> CSV.

It is the comparison point for `magfix correct --method paper` (benches/README.md),
not a reference implementation: no QC flags, no residual screening, no
uncertainty. eps is magfix's rule (4 x the median k-distance, k = min_samples),
computed with sklearn's NearestNeighbors on every point, as a user would.

    python3 -m venv /tmp/perf-venv
    /tmp/perf-venv/bin/pip install numpy pandas scikit-learn scipy
    /tmp/perf-venv/bin/python benches/numpy_pipeline.py IN.csv OUT.csv \
        --field-nt 50000 --dip-deg 65 [--min-samples 70] [--eps-nt E]
"""

import argparse
import sys
import time

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar
from sklearn.cluster import DBSCAN
from sklearn.neighbors import NearestNeighbors


def fit_ellipse_halir_flusser(x, y):
    """Halir & Flusser (1998) numerically stable direct least-squares ellipse
    fit. Returns conic coefficients (a, b, c, d, e, f) of
    a x^2 + b xy + c y^2 + d x + e y + f = 0. Coordinates are centred and
    scaled first for conditioning."""
    mx, my = x.mean(), y.mean()
    s = np.sqrt(((x - mx) ** 2 + (y - my) ** 2).mean())
    u, v = (x - mx) / s, (y - my) / s
    d1 = np.column_stack([u * u, u * v, v * v])
    d2 = np.column_stack([u, v, np.ones_like(u)])
    s1, s2, s3 = d1.T @ d1, d1.T @ d2, d2.T @ d2
    t = -np.linalg.solve(s3, s2.T)
    m = s1 + s2 @ t
    m = np.array([m[2] / 2.0, -m[1], m[0] / 2.0])
    w, vec = np.linalg.eig(m)
    vec = np.real(vec)
    cond = 4 * vec[0] * vec[2] - vec[1] ** 2
    a1 = vec[:, np.argmax(cond > 0)]
    a2 = t @ a1
    A, B, C, D, E, F = np.concatenate([a1, a2])
    # Undo the scaling u = (x - mx)/s, v = (y - my)/s.
    A, B, C = A / s**2, B / s**2, C / s**2
    D, E = D / s, E / s
    Dn = D - 2 * A * mx - B * my
    En = E - 2 * C * my - B * mx
    Fn = A * mx**2 + B * mx * my + C * my**2 - D * mx - E * my + F
    return A, B, C, Dn, En, Fn


def ellipse_to_circle(conic):
    """Centre and the 2x2 map taking the ellipse to a centred circle of the
    same area (radius = geometric mean of the semi-axes)."""
    A, B, C, D, E, F = conic
    M = np.array([[A, B / 2], [B / 2, C]])
    centre = np.linalg.solve(2 * M, [-D, -E])
    k = -(F + 0.5 * (D * centre[0] + E * centre[1]))
    Q = M / k  # (p - c)^T Q (p - c) = 1
    w, V = np.linalg.eigh(Q)
    semi = 1.0 / np.sqrt(w)
    r = np.sqrt(semi[0] * semi[1])
    # p' = r * Q^(1/2) (p - c): the ellipse onto the circle of radius r.
    T = r * (V @ np.diag(np.sqrt(w)) @ V.T)
    return centre, T


def attitude(g, b):
    gx, gy, gz = g.T
    bx, by, bz = b.T
    gxy2 = gx * gx + gy * gy
    gn = np.sqrt(gxy2 + gz * gz)
    inc = np.degrees(np.arctan2(np.sqrt(gxy2), gz))
    azi = np.degrees(np.arctan2(gn * (gx * by - gy * bx), bz * gxy2 - gz * (gx * bx + gy * by))) % 360.0
    gtf = np.degrees(np.arctan2(-gx, -gy)) % 360.0
    return inc, azi, gtf


def correct_group(df, field_nt, dip_deg, min_samples, eps_nt):
    g = df[["gx", "gy", "gz"]].to_numpy()
    b = df[["bx", "by", "bz"]].to_numpy()
    xy = b[:, :2]
    if eps_nt is None:
        nn = NearestNeighbors(n_neighbors=min_samples).fit(xy)
        kd, _ = nn.kneighbors(xy)
        eps_nt = 4.0 * np.median(kd[:, -1])
    labels = DBSCAN(eps=eps_nt, min_samples=min_samples).fit_predict(xy)
    keep = labels >= 0
    centre, T = ellipse_to_circle(fit_ellipse_halir_flusser(xy[keep, 0], xy[keep, 1]))
    bxy = (xy - centre) @ T.T
    gn = np.linalg.norm(g, axis=1)
    gu = g / gn[:, None]
    bv_ref = field_nt * np.sin(np.radians(dip_deg))
    bh_ref = field_nt * np.cos(np.radians(dip_deg))
    gk, bk, bxyk = gu[keep], b[keep], bxy[keep]

    def v(dbz):
        bz = bk[:, 2] - dbz
        bv = gk[:, 0] * bxyk[:, 0] + gk[:, 1] * bxyk[:, 1] + gk[:, 2] * bz
        btot2 = bxyk[:, 0] ** 2 + bxyk[:, 1] ** 2 + bz**2
        bh = np.sqrt(np.maximum(btot2 - bv * bv, 0.0))
        return np.mean((bv - bv_ref) ** 2 + (bh - bh_ref) ** 2)

    dbz = minimize_scalar(v, bounds=(-5000.0, 5000.0), method="bounded", options={"xatol": 0.01}).x
    bc = np.column_stack([bxy, b[:, 2] - dbz])
    inc, azi_raw, gtf = attitude(g, b)
    _, azi, _ = attitude(g, bc)
    btot = np.linalg.norm(bc, axis=1)
    dip = np.degrees(np.arcsin(np.clip(np.sum(gu * bc, axis=1) / btot, -1, 1)))
    out = df.copy()
    out["inc_deg"] = inc
    out["azi_raw_deg"] = azi_raw
    out["azi_deg"] = azi
    out["gtf_deg"] = gtf
    out["bx_corr"], out["by_corr"], out["bz_corr"] = bc[:, 0], bc[:, 1], bc[:, 2]
    out["g_total"] = gn
    out["b_total"] = btot
    out["dip_deg"] = dip
    out["noise"] = ~keep
    out["cluster"] = labels
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--field-nt", type=float, required=True)
    ap.add_argument("--dip-deg", type=float, required=True)
    ap.add_argument("--min-samples", type=int, default=70)
    ap.add_argument("--eps-nt", type=float, default=None)
    a = ap.parse_args()
    t0 = time.perf_counter()
    df = pd.read_csv(a.input)
    t1 = time.perf_counter()
    parts = [correct_group(gdf, a.field_nt, a.dip_deg, a.min_samples, a.eps_nt)
             for _, gdf in df.groupby("group", sort=False)]
    out = pd.concat(parts).loc[df.index]
    t2 = time.perf_counter()
    out.to_csv(a.output, index=False, float_format="%.6f")
    t3 = time.perf_counter()
    print(f"read {t1 - t0:.2f} s, correct {t2 - t1:.2f} s, write {t3 - t2:.2f} s, total {t3 - t0:.2f} s",
          file=sys.stderr)


if __name__ == "__main__":
    main()
