"""magfix.correct on a 1M-row DataFrame against `magfix correct` on the same
data (issue 12: at most 1.5x the CLI's time, pandas' CSV parsing excluded).

    cargo build --release -p magfix-cli --bin magfix
    python3 -m venv /tmp/mfv && /tmp/mfv/bin/pip install ./python pandas
    /tmp/mfv/bin/python benches/python_1m.py [--runs 5] [--work /tmp/magfix-cli1m]

The input is benches/cli_1m.sh's (100 rotation groups of 72 stations x 140
samples, 1 008 000 rows), made with the release binary when missing. The
CLI is timed end to end (it reads and parses the CSV, corrects, formats and
writes the CSV); magfix.correct from the DataFrame in memory to the output
DataFrame (pandas' read_csv is not counted). Both with the same method,
reference and thread count; each figure is the minimum and median of
`--runs` runs after one warm-up, the CLI and magfix.correct run alternately
so that both see the same machine load. Results: benches/README.md.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

import magfix

REPO = Path(__file__).resolve().parents[1]
REF = ["--field-nt", "50000", "--dip-deg", "65"]


def timed(f, g, runs):
    """Times f and g alternately (so that both see the same machine load),
    after one warm-up of each: (min, median) of each."""
    f()
    g()
    tf, tg = [], []
    for _ in range(runs):
        for fn, t in ((f, tf), (g, tg)):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
    return (min(tf), statistics.median(tf)), (min(tg), statistics.median(tg))


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--work", default=os.environ.get("WORK", "/tmp/magfix-cli1m"))
    ap.add_argument("--bin", default=None, help="the magfix binary (default: target/release/magfix)")
    a = ap.parse_args()
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    binary = Path(a.bin) if a.bin else target / "release" / "magfix"
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    src = work / "in.csv"
    if not src.exists() or src.stat().st_size == 0:
        az = ",".join(f"{1 + 3.6 * i:.1f}" for i in range(100))
        subprocess.run([str(binary), "simulate", "rotation", "--azimuths-deg", az,
                        "--samples-per-station", "140", "--seed", "5", *REF, "-o", str(src)],
                       check=True)
    df = pd.read_csv(src)
    print(f"input: {len(df)} rows, {src.stat().st_size} bytes; pandas {pd.__version__}, "
          f"numpy {np.__version__}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
          f"magfix from {Path(magfix.__file__).parent}")
    out = work / "py_bench_out.csv"
    rows = []
    for method in ["auto", "paper", "none"]:
        for threads in [1, 2]:
            def cli():
                if out.exists():
                    out.unlink()  # as cli_1m.sh: freeing the old file is not the program's work
                subprocess.run([str(binary), "correct", str(src), "-o", str(out), *REF,
                                "--method", method, "--threads", str(threads)],
                               check=True, stderr=subprocess.DEVNULL)

            def py():
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", magfix.MagfixWarning)
                    magfix.correct(df, field_nt=50000, dip_deg=65, method=method, threads=threads)

            c, p = timed(cli, py, a.runs)
            rows.append((method, threads, c, p))
            print(f"{method:5} threads {threads}: CLI {c[0]:.3f} s (median {c[1]:.3f}), "
                  f"magfix.correct {p[0]:.3f} s (median {p[1]:.3f}), ratio {p[0] / c[0]:.2f}",
                  flush=True)
    print()
    print("| method | threads | CLI min / median (s) | magfix.correct min / median (s) | ratio (min) |")
    print("|---|---|---|---|---|")
    for method, threads, c, p in rows:
        print(f"| `{method}` | {threads} | {c[0]:.3f} / {c[1]:.3f} | {p[0]:.3f} / {p[1]:.3f} | {p[0] / c[0]:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
