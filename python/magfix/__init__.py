"""magfix: magnetic interference correction for MWD surveys.

The Python face of the magfix engine. Every number comes from the same Rust
code as the ``magfix`` command line, so a DataFrame corrected here and the
same data written as CSV and corrected by ``magfix correct`` give the same
values (the same float64 before the command's formatting).

Functions:
    correct: correct a survey (``magfix correct``).
    qc: the QC summaries of a survey (``magfix qc --format json``).
    reference: a geomagnetic model's field (``magfix reference --format json``).

Exceptions:
    MagfixError: bad survey data or a method refusing it (a ``ValueError``).
    MagfixWarning: the warnings the command prints on standard error.
"""

from __future__ import annotations

import datetime as _dt
import json as _json
import numbers as _numbers
import warnings as _warnings
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as _np

from . import _magfix
from ._data import Table as _Table
from ._errors import MagfixError, MagfixWarning

__all__ = [
    "ADDED_COLUMNS",
    "MagfixError",
    "MagfixWarning",
    "correct",
    "qc",
    "reference",
]

#: The columns :func:`correct` appends, in order (as ``magfix correct``).
ADDED_COLUMNS: Tuple[str, ...] = tuple(_magfix.ADDED_COLUMNS)

DateLike = Union[str, _dt.date]


def _date_text(date: Optional[DateLike]) -> Optional[str]:
    if date is None or isinstance(date, str):
        return date
    if isinstance(date, _dt.date):
        return date.strftime("%Y-%m-%d")
    raise TypeError(f"date: expected 'YYYY-MM-DD' or a datetime.date, got {type(date).__name__}")


def _run(data: Any, check_clash: bool, options: Dict[str, Any]) -> Tuple[_Table, Dict[str, Any], List[Dict[str, Any]]]:
    """Reads the data's columns, runs the engine, returns the table, the
    engine's result and the summaries (warnings emitted)."""
    table = _Table(data)
    group_by = options.get("group_by")
    if group_by is not None and not isinstance(group_by, str):
        raise TypeError(f"group_by: expected a column name (str), got {type(group_by).__name__}")
    cols = _magfix.columns(table.names, group_by)
    readings = [table.numbers(i) for i in cols["required"]]
    md = table.numbers(cols["md"]) if cols["md"] is not None else None
    station = table.labels(cols["station"]) if cols["station"] is not None else None
    group = table.labels(cols["group"]) if cols["group"] is not None else None
    options = dict(options)
    options["date"] = _date_text(options.get("date"))
    result = _magfix.correct(
        table.names, readings, md, station, group, check_clash=check_clash, **options
    )
    summaries = _json.loads(result["summaries"])
    if table.nrows == 0:
        _warnings.warn("the data have no rows", MagfixWarning, stacklevel=3)
    for s in summaries:
        for w in s.get("warnings", []):
            _warnings.warn(f"group '{s['group']}': {w}", MagfixWarning, stacklevel=3)
    return table, result, summaries


_REAL = {
    "field_nt", "dip_deg", "declination_deg", "grid_convergence_deg", "lat", "lon",
    "altitude_m", "min_inc_deg", "tol_g_mg", "tol_b_nt", "tol_dip_deg", "xy_scale_sigma",
}
_WHOLE = {"min_samples", "threads"}
_TEXT = {"method", "model", "group_by", "g_unit", "b_unit", "msa_terms", "axes", "g_axes", "b_axes"}


def _options(**kw: Any) -> Dict[str, Any]:
    """The keyword arguments, type-checked (ranges are the engine's)."""
    for name, v in kw.items():
        if v is None:
            continue
        if name in _REAL or (name == "eps_nt" and not isinstance(v, str)):
            if isinstance(v, bool) or not isinstance(v, _numbers.Real):
                raise TypeError(f"{name}: expected a number, got {type(v).__name__}")
            kw[name] = float(v)
        elif name in _WHOLE:
            if isinstance(v, bool) or not isinstance(v, _numbers.Integral):
                raise TypeError(f"{name}: expected a whole number, got {type(v).__name__}")
            kw[name] = int(v)
        elif name in _TEXT and not isinstance(v, str):
            raise TypeError(f"{name}: expected a str, got {type(v).__name__}")
    return kw


def correct(
    data: Any,
    *,
    method: str = "auto",
    field_nt: Optional[float] = None,
    dip_deg: Optional[float] = None,
    declination_deg: Optional[float] = None,
    grid_convergence_deg: Optional[float] = None,
    lat: Optional[float] = None,
    lon: Optional[float] = None,
    date: Optional[DateLike] = None,
    altitude_m: float = 0.0,
    model: Optional[str] = None,
    group_by: Optional[str] = None,
    g_unit: Optional[str] = None,
    eps_nt: Union[float, str, None] = None,
    min_samples: Optional[int] = None,
    msa_terms: Optional[str] = None,
    threads: Optional[int] = None,
    b_unit: Optional[str] = None,
    axes: Optional[str] = None,
    g_axes: Optional[str] = None,
    b_axes: Optional[str] = None,
    min_inc_deg: Optional[float] = None,
    tol_g_mg: Optional[float] = None,
    tol_b_nt: Optional[float] = None,
    tol_dip_deg: Optional[float] = None,
    xy_scale_sigma: Optional[float] = None,
) -> Tuple[Any, List[Dict[str, Any]]]:
    """Corrects a survey: ``magfix correct`` on a DataFrame.

    Args:
        data: A pandas DataFrame, or a dict of 1-D NumPy arrays, with the
            columns ``magfix correct`` reads: ``gx, gy, gz, bx, by, bz``
            (names case-insensitive, surrounding spaces ignored), optional
            ``station``, ``group`` (or the ``group_by`` column) and ``md``;
            any other column is carried through unchanged. Numeric columns
            are read as float64 (without copying when they are float64
            already; NaN is an empty cell); a column of another kind is read
            as text, cell by cell, as the command reads a file.
        method: ``"auto"`` (default), ``"paper"``, ``"msa"``,
            ``"short-collar"`` or ``"none"`` (``--method``).
        field_nt, dip_deg: The reference field, total (nT) and dip (degrees),
            (``--field-nt``, ``--dip-deg``).
        declination_deg, grid_convergence_deg: For true and grid azimuths
            (degrees; need a reference).
        lat, lon, date, altitude_m, model: The reference from a geomagnetic
            model instead: place (degrees, m above the WGS84 ellipsoid), date
            (``"YYYY-MM-DD"`` or a ``datetime.date``) and ``"igrf14"`` or
            ``"wmm2025"`` (default: WMM2025 within 2025-2030, else IGRF-14).
        group_by: The column whose values define the correction groups
            (default: ``group`` when there is one, else one group).
        g_unit, b_unit: ``"g"``, ``"mps2"``, ``"mg"``; ``"nt"``, ``"ut"``,
            ``"gauss"`` (default: detected per group).
        eps_nt: DBSCAN radius in nT, or ``"auto"`` (default).
        min_samples: DBSCAN minimum samples (default: from the stations).
        msa_terms: ``"biases"``, ``"biases+scales"`` or
            ``"biases+scales+cross"`` (``--method msa``).
        threads: Worker threads (default: all cores). The result does not
            depend on it.
        axes, g_axes, b_axes: The data's tool frame as a signed permutation
            such as ``"-y,x,z"`` (``--axes``; ``axes`` for both sensors).
        min_inc_deg, tol_g_mg, tol_b_nt, tol_dip_deg, xy_scale_sigma: As the
            options of the same names of ``magfix correct``.

    Every argument has the command's valid range; a value outside it raises
    ``ValueError`` naming the argument, a value of the wrong type
    ``TypeError``.

    Returns:
        ``(frame, summaries)``: ``frame`` is the same kind of object as
        ``data`` (a DataFrame with the same index, or a new dict) holding
        every input column unchanged followed by :data:`ADDED_COLUMNS`, one
        row per input row in input order. Empty cells are NaN (``azi_*`` of
        a vertical tool, ``azi_true_deg`` without a declination,
        ``cluster`` where no screening ran) or None (``qc`` with no
        reference and no note). ``summaries`` is one dict per group, equal
        to the JSON ``magfix correct --summary`` writes.

    Raises:
        MagfixError: Bad data (with ``row``, ``line`` and ``column``), or a
            method refusing a group; the message is the command's.
        ValueError, TypeError: A bad argument, named.

    The GIL is released while the engine works.

    Example:
        >>> import pandas as pd, magfix
        >>> df = pd.read_csv("fixtures/rotation.csv", float_precision="round_trip")
        >>> out, summaries = magfix.correct(df, field_nt=50000, dip_deg=65)
        >>> round(summaries[0]["axial"]["delta_bz_nt"])
        1149
    """
    options = _options(
        method=method, field_nt=field_nt, dip_deg=dip_deg, declination_deg=declination_deg,
        grid_convergence_deg=grid_convergence_deg, lat=lat, lon=lon, date=date,
        altitude_m=altitude_m, model=model, group_by=group_by, g_unit=g_unit, eps_nt=eps_nt,
        min_samples=min_samples, msa_terms=msa_terms, threads=threads, b_unit=b_unit, axes=axes,
        g_axes=g_axes, b_axes=b_axes, min_inc_deg=min_inc_deg, tol_g_mg=tol_g_mg,
        tol_b_nt=tol_b_nt, tol_dip_deg=tol_dip_deg, xy_scale_sigma=xy_scale_sigma,
    )
    table, result, summaries = _run(data, True, options)
    added: Dict[str, Any] = dict(result["columns"])
    texts = result["qc_texts"]
    lut = _np.empty(len(texts) + 1, dtype=object)
    lut[: len(texts)] = texts
    lut[len(texts)] = None
    added["qc"] = lut[result["qc_codes"]]
    return table.with_columns(added), summaries


def qc(
    data: Any,
    *,
    method: str = "auto",
    field_nt: Optional[float] = None,
    dip_deg: Optional[float] = None,
    declination_deg: Optional[float] = None,
    grid_convergence_deg: Optional[float] = None,
    lat: Optional[float] = None,
    lon: Optional[float] = None,
    date: Optional[DateLike] = None,
    altitude_m: float = 0.0,
    model: Optional[str] = None,
    group_by: Optional[str] = None,
    g_unit: Optional[str] = None,
    eps_nt: Union[float, str, None] = None,
    min_samples: Optional[int] = None,
    msa_terms: Optional[str] = None,
    threads: Optional[int] = None,
    b_unit: Optional[str] = None,
    axes: Optional[str] = None,
    g_axes: Optional[str] = None,
    b_axes: Optional[str] = None,
    min_inc_deg: Optional[float] = None,
    tol_g_mg: Optional[float] = None,
    tol_b_nt: Optional[float] = None,
    tol_dip_deg: Optional[float] = None,
    xy_scale_sigma: Optional[float] = None,
) -> List[Dict[str, Any]]:
    """The QC of a survey before and after correction: ``magfix qc
    --format json``.

    Takes the arguments of :func:`correct` and returns its ``summaries``
    (one dict per group; ``qc_before`` and ``qc_after`` hold the counts and
    worst deviations, ``None`` without a reference to check against). As
    the command, it does not refuse input columns named like the added
    columns. Raises as :func:`correct`.

    Example:
        >>> import pandas as pd, magfix
        >>> df = pd.read_csv("fixtures/rotation.csv", float_precision="round_trip")
        >>> [s["qc_after"]["n_fail"] for s in magfix.qc(df, field_nt=50000, dip_deg=65)][:1]
        [14]
    """
    options = _options(
        method=method, field_nt=field_nt, dip_deg=dip_deg, declination_deg=declination_deg,
        grid_convergence_deg=grid_convergence_deg, lat=lat, lon=lon, date=date,
        altitude_m=altitude_m, model=model, group_by=group_by, g_unit=g_unit, eps_nt=eps_nt,
        min_samples=min_samples, msa_terms=msa_terms, threads=threads, b_unit=b_unit, axes=axes,
        g_axes=g_axes, b_axes=b_axes, min_inc_deg=min_inc_deg, tol_g_mg=tol_g_mg,
        tol_b_nt=tol_b_nt, tol_dip_deg=tol_dip_deg, xy_scale_sigma=xy_scale_sigma,
    )
    return _run(data, False, options)[2]


def reference(
    lat: float,
    lon: float,
    date: DateLike,
    altitude_m: float = 0.0,
    model: Optional[str] = None,
) -> Dict[str, Any]:
    """The geomagnetic field at a place and date: ``magfix reference
    --format json``.

    Args:
        lat, lon: WGS84 geodetic latitude and longitude, degrees.
        date: ``"YYYY-MM-DD"`` or a ``datetime.date``.
        altitude_m: Height above the WGS84 ellipsoid, m.
        model: ``"igrf14"`` or ``"wmm2025"`` (default: WMM2025 within
            2025-2030, else IGRF-14).

    Returns:
        A dict with the keys of the command's JSON: ``total_nt``,
        ``dip_deg``, ``declination_deg``, ``horizontal_nt``, ``north_nt``,
        ``east_nt``, ``down_nt``, ``model``, ``decimal_year``, ``date``,
        ``lat_deg``, ``lon_deg``, ``altitude_m``.

    Raises:
        ValueError: An argument out of range, or a date outside the model's
            validity, named.

    Example:
        >>> import magfix
        >>> magfix.reference(60.0, 5.0, "2026-06-01")["model"]
        'wmm2025'
    """
    o = _options(lat=lat, lon=lon, altitude_m=altitude_m, model=model)
    if date is None:
        raise TypeError("date: expected 'YYYY-MM-DD' or a datetime.date, got None")
    text = _magfix.reference(o["lat"], o["lon"], _date_text(date), o["altitude_m"], o["model"])
    return _json.loads(text)
