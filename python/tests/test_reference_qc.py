"""magfix.reference and magfix.qc against their commands."""

from __future__ import annotations

import datetime
import json
import warnings

import pandas as pd
import pytest

import magfix
from conftest import FIXTURES, read_csv


@pytest.mark.parametrize(
    "lat,lon,date,alt,model",
    [
        (60.0, 5.0, "2026-06-01", 0.0, None),
        (-33.9, 18.4, "2010-03-15", 1200.0, None),
        (58.5, 1.75, "2027-12-31", 30.0, "igrf14"),
        (89.9, -179.0, "1950-01-01", 0.0, "igrf14"),
    ],
)
def test_reference_equals_the_cli(cli, lat, lon, date, alt, model):
    args = ["reference", "--lat", str(lat), "--lon", str(lon), "--date", date,
            "--altitude-m", str(alt), "--format", "json"]
    if model:
        args += ["--model", model]
    want = json.loads(cli.run(*args).stdout)
    got = magfix.reference(lat, lon, date, altitude_m=alt, model=model)
    assert got == want
    assert set(got) >= {"total_nt", "dip_deg", "declination_deg", "model", "decimal_year"}


def test_reference_takes_a_date_object():
    assert magfix.reference(60, 5, datetime.date(2026, 6, 1)) == magfix.reference(60, 5, "2026-06-01")


def test_reference_refuses_a_date_outside_the_model():
    with pytest.raises(ValueError, match="date") as e:
        magfix.reference(60, 5, "2010-01-01", model="wmm2025")
    assert "WMM2025" in str(e.value)
    with pytest.raises(ValueError, match="lat"):
        magfix.reference(91, 5, "2026-01-01")


@pytest.mark.parametrize("fixture", ["rotation.csv", "well.csv"])
def test_qc_equals_the_cli_json(cli, fixture):
    path = FIXTURES / fixture
    want = json.loads(cli.run("qc", str(path), "--field-nt", "50000", "--dip-deg", "65",
                              "--format", "json").stdout)
    df = read_csv(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        got = magfix.qc(df, field_nt=50000, dip_deg=65)
    assert got == want


def test_geomagnetic_reference_in_correct_is_the_reference_commands_field():
    df = read_csv(FIXTURES / "well.csv")
    r = magfix.reference(60.0, 5.0, "2026-06-01")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", magfix.MagfixWarning)
        _, s = magfix.correct(df, lat=60.0, lon=5.0, date="2026-06-01", method="none")
    assert s[0]["reference"]["total_nt"] == r["total_nt"]
    assert s[0]["reference"]["declination_deg"] == r["declination_deg"]
