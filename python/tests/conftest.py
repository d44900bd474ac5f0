"""Shared fixtures: the repository, the `magfix` binary to compare with, and
the CLI's output parsed back."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures"


def _binary() -> Path:
    """The `magfix` binary of this checkout: $MAGFIX_BIN, else the debug
    build of target/ (built when missing or stale by cargo, a no-op after
    `cargo test`)."""
    env = os.environ.get("MAGFIX_BIN")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    subprocess.run(
        ["cargo", "build", "--locked", "-q", "-p", "magfix-cli", "--bin", "magfix"],
        cwd=REPO,
        check=True,
    )
    return target / "debug" / "magfix"


@pytest.fixture(scope="session")
def magfix_bin() -> Path:
    return _binary()


class Cli:
    """Runs the `magfix` binary."""

    def __init__(self, binary: Path) -> None:
        self.binary = binary

    def run(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [str(self.binary), *args], cwd=REPO, capture_output=True, text=True
        )
        if check and p.returncode != 0:
            raise AssertionError(f"magfix {' '.join(args)} failed ({p.returncode}): {p.stderr}")
        return p

    def error_message(self, path: Path, p: subprocess.CompletedProcess) -> str:
        """The message of a failed run without `magfix: error: <file>: `."""
        assert p.returncode == 1, p.stderr
        lines = [l for l in p.stderr.splitlines() if l.startswith("magfix: error: ")]
        assert len(lines) == 1, p.stderr
        prefix = f"magfix: error: {path}: "
        assert lines[0].startswith(prefix), lines[0]
        return lines[0][len(prefix):]

    def correct(self, path: Path, tmp: Path, args: list) -> tuple:
        """`magfix correct` → (CSV text, summaries)."""
        out, summary = tmp / "out.csv", tmp / "summary.json"
        self.run("correct", str(path), "-o", str(out), "--summary", str(summary), *args)
        return out.read_text(), json.loads(summary.read_text())


@pytest.fixture(scope="session")
def cli(magfix_bin: Path) -> Cli:
    return Cli(magfix_bin)


def read_csv(path) -> "pd.DataFrame":
    """A CSV as pandas reads it, every float the one the CLI's reader gives
    (pandas 3 parses floats exactly by default; older pandas needs
    `float_precision="round_trip"`)."""
    if int(pd.__version__.split(".")[0]) >= 3:
        return pd.read_csv(path)
    return pd.read_csv(path, float_precision="round_trip")
