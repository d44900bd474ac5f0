"""magfix: magnetic interference correction for MWD surveys.

The Python face of the magfix engine. Every number comes from the same Rust
code as the ``magfix`` command line, so a DataFrame corrected here and the
same data written as CSV and corrected by ``magfix correct`` give the same
values (the same float64 before the command's formatting).

Functions:
    correct: correct a survey (``magfix correct``).
    qc: the QC summaries of a survey (``magfix qc --format json``).
    reference: a geomagnetic model's field (``magfix reference --format json``).
    simulate: a synthetic survey with its truth (``magfix simulate``).
    survey: positions and their uncertainty (``magfix survey``).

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
    "simulate",
    "survey",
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
    for w in result["warnings"]:
        _warnings.warn(w, MagfixWarning, stacklevel=3)
    return table, result, summaries


_REAL = {
    "gravity_mps2", "sigma", "vs_azimuth_deg",
    "field_nt", "dip_deg", "declination_deg", "grid_convergence_deg", "lat", "lon",
    "altitude_m", "min_inc_deg", "tol_g_mg", "tol_b_nt", "tol_dip_deg", "xy_scale_sigma",
    "reference_sigma_nt", "reference_dip_sigma_deg",
}
_WHOLE = {"min_samples", "threads"}
_TEXT = {
    "method", "model", "group_by", "g_unit", "b_unit", "msa_terms", "axes", "g_axes", "b_axes",
    "reference_kind", "md_unit", "azi_ref", "md_column", "inc_column", "azi_column",
    "delimiter", "tool_code", "reference_quality",
}
_FLAG = {"split_runs", "shared_interference", "drop_noise"}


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
        elif name in _FLAG:
            if not isinstance(v, (bool, _np.bool_)):
                raise TypeError(f"{name}: expected True or False, got {type(v).__name__}")
            kw[name] = bool(v)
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
    reference_kind: Optional[str] = None,
    reference_sigma_nt: Optional[float] = None,
    reference_dip_sigma_deg: Optional[float] = None,
    split_runs: bool = False,
    shared_interference: bool = False,
    drop_noise: bool = False,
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
            options of the same names of ``magfix correct``: the azimuth's
            inclination limit (degrees), the QC tolerances (mg, nT,
            degrees) and the 1σ prior on the x-y soft-iron scale.
        reference_kind: What the reference field is, which sets the 1σ of
            its own error that MSA estimates as a reference correction:
            ``"standard-model"`` (default: 88 nT, 0.14°), ``"ifr1"``,
            ``"ifr2"`` or ``"exact"`` (no reference correction)
            (``--reference-kind``).
        reference_sigma_nt, reference_dip_sigma_deg: 1σ of the reference's
            total field (nT) and dip (degrees), replacing the kind's; not
            with ``reference_kind="exact"``.
        split_runs: Split a group where MSA finds a change of the axial
            interference and correct each part on its own (summaries
            ``GROUP#1``, ``GROUP#2``, ...) (``--split-runs``).
        shared_interference: Fit one hard-iron vector and one x-y soft-iron
            block across all the groups (rotation tests of one tool at
            several bearings, ``method="auto"``, a reference needed)
            (``--shared-interference``); data that are not rotation tests
            raise :class:`MagfixError`.
        drop_noise: Leave the rows screened out as noise out of ``frame``
            (``--drop-noise``; default: kept and flagged).

    Every argument has the command's valid range; a value outside it raises
    ``ValueError`` naming the argument, a value of the wrong type
    ``TypeError``.

    Returns:
        ``(frame, summaries)``: ``frame`` is the same kind of object as
        ``data`` (a DataFrame with the same index, or a new dict) holding
        every input column unchanged followed by :data:`ADDED_COLUMNS`, one
        row per input row in input order (without the noise rows with
        ``drop_noise``). Empty cells are NaN (``azi_*`` of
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
        >>> df = pd.read_csv("fixtures/rotation.csv")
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
        reference_kind=reference_kind, reference_sigma_nt=reference_sigma_nt,
        reference_dip_sigma_deg=reference_dip_sigma_deg, split_runs=split_runs,
        shared_interference=shared_interference,
    )
    table, result, summaries = _run(data, True, options)
    added: Dict[str, Any] = dict(result["columns"])
    texts = result["qc_texts"]
    lut = _np.empty(len(texts) + 1, dtype=object)
    lut[: len(texts)] = texts
    lut[len(texts)] = None
    added["qc"] = lut[result["qc_codes"]]
    # In the command's order (the extension's list is the CLI's own).
    added = {name: added[name] for name in ADDED_COLUMNS}
    frame = table.with_columns(added)
    if drop_noise:
        frame = table.without_rows(frame, added["noise"])
    return frame, summaries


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
    reference_kind: Optional[str] = None,
    reference_sigma_nt: Optional[float] = None,
    reference_dip_sigma_deg: Optional[float] = None,
    split_runs: bool = False,
    shared_interference: bool = False,
) -> List[Dict[str, Any]]:
    """The QC of a survey before and after correction: ``magfix qc
    --format json``.

    Takes the arguments of :func:`correct` (but ``drop_noise``) and
    returns its ``summaries``
    (one dict per group; ``qc_before`` and ``qc_after`` hold the counts and
    worst deviations, ``None`` without a reference to check against). As
    the command, it does not refuse input columns named like the added
    columns. Raises as :func:`correct`.

    Example:
        >>> import pandas as pd, magfix
        >>> df = pd.read_csv("fixtures/rotation.csv")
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
        reference_kind=reference_kind, reference_sigma_nt=reference_sigma_nt,
        reference_dip_sigma_deg=reference_dip_sigma_deg, split_runs=split_runs,
        shared_interference=shared_interference,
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


def _frame(columns: Dict[str, Any], groups: List[str], as_pandas: Optional[bool]) -> Any:
    """Columns (``group`` as codes into ``groups``) as a DataFrame, or a
    dict of arrays without pandas."""
    out = dict(columns)
    out["group"] = _np.asarray(groups, dtype=object)[columns["group"]]
    if "kind" in out:
        out["kind"] = _np.asarray(out["kind"], dtype=object)
    if as_pandas is False:
        return out
    try:
        import pandas as pd
    except ImportError:
        if as_pandas:
            raise
        return out
    return pd.DataFrame(out)


def simulate(kind: str, *, as_pandas: Optional[bool] = None, **params: Any) -> Tuple[Any, Any, Dict[str, Any]]:
    """A synthetic survey with known truth: ``magfix simulate rotation`` or
    ``magfix simulate well``, without files.

    Args:
        kind: ``"rotation"`` (a rotation bench test: fixed inclination, one
            group per azimuth, the toolface swept in steps, several samples
            per toolface station) or ``"well"`` (one survey per station
            along a build-and-turn path, random toolface, groups are BHA
            runs).
        as_pandas: DataFrames (default when pandas is installed) or dicts
            of NumPy arrays (``False``).
        **params: The command's options, named as the options with ``_``
            for ``-`` and with its defaults and valid ranges (``magfix
            simulate rotation --help``): ``seed`` (default 1), ``field_nt``
            (50000), ``dip_deg`` (65), ``g_unit`` (``"g"`` or ``"mps2"``);
            the injected errors ``hard_iron_nt`` (3 numbers, default
            ``(120, -80, 650)``), ``hard_iron_random=True`` with
            ``hard_iron_radial_max_nt`` (300) and
            ``hard_iron_axial_range_nt`` (``(-1500, 1500)``),
            ``soft_iron_scale`` (``(1.01, 0.99)``), ``soft_iron_cross``
            (0.004), ``noise_nt`` (25), ``noise_g`` (0.0005),
            ``spike_fraction`` (0.006 rotation, 0 well), ``spike_nt``
            (``(800, 4000)``), ``bursts`` (1 rotation, 0 well),
            ``burst_len`` (6), ``burst_nt`` (``(500, 2500)``); for a
            rotation test ``inc_deg`` (30), ``azimuths_deg`` (``[30, 60,
            120, 150, 210, 240, 300, 330]``), ``toolface_step_deg`` (5),
            ``toolface_start_deg`` (0), ``samples_per_station`` (10),
            ``earth_field_nt`` (3 numbers, none by default) and
            ``earth_field_frame`` (``"bearing"`` or ``"ned"``); for a well
            ``stations`` (150), ``runs`` (1), ``md_start_m`` (300),
            ``md_step_m`` (30), ``start_inc_deg`` (2),
            ``build_deg_per_30m`` (1.5), ``max_inc_deg`` (70),
            ``start_azi_deg`` (40), ``turn_deg_per_30m`` (0.5),
            ``disturbed_stations`` (0), ``disturbed_start`` (0),
            ``disturbed_ned_nt`` (``(300, -200, 450)``).

    Returns:
        ``(frame, truth, params)``: ``frame`` holds the columns of the
        readings CSV (``group, station, sample`` or ``md``, ``gx, gy, gz,
        bx, by, bz``), ready for :func:`correct`; ``truth`` those of
        ``--truth`` row by row (``inc_deg, azi_deg, gtf_deg, outlier, kind,
        azi_noise_only_deg, offset_x_nt, offset_y_nt, offset_z_nt``;
        ``azi_noise_only_deg`` NaN where the azimuth is undefined);
        ``params`` the dict of ``--params``. The numbers are the
        simulator's float64; the command's CSV rounds them to its printed
        decimals (G 7 in g, B and md 3, truth angles 6). The same seed and
        parameters give the same values.

    Raises:
        ValueError: A parameter out of its range or a combination the
            command refuses, named; TypeError: a parameter of the wrong
            type or one ``kind`` does not take.

    Example:
        >>> import magfix
        >>> frame, truth, params = magfix.simulate("rotation", azimuths_deg=[60, 150], seed=3)
        >>> len(frame), list(frame.columns[:3]), int(truth["outlier"].sum()) > 0
        (1440, ['group', 'station', 'sample'], True)
    """
    if not isinstance(kind, str):
        raise TypeError(f"kind: expected 'rotation' or 'well', got {type(kind).__name__}")
    r = _magfix.simulate(kind, params)
    return (
        _frame(r["rows"], r["groups"], as_pandas),
        _frame(r["truth"], r["groups"], as_pandas),
        _json.loads(r["params"]),
    )


def survey(
    data: Any,
    *,
    correct_summary: Any = None,
    md_unit: Optional[str] = None,
    azi_ref: Optional[str] = None,
    md_column: Optional[str] = None,
    inc_column: Optional[str] = None,
    azi_column: Optional[str] = None,
    group_by: Optional[str] = None,
    delimiter: Optional[str] = None,
    tool_code: Optional[str] = None,
    error_model: Any = None,
    reference_quality: Optional[str] = None,
    gravity_mps2: Optional[float] = None,
    sigma: Optional[float] = None,
    tie_on: Optional[Tuple[float, float, float, float]] = None,
    vs_azimuth_deg: Optional[float] = None,
    field_nt: Optional[float] = None,
    dip_deg: Optional[float] = None,
    declination_deg: Optional[float] = None,
    grid_convergence_deg: Optional[float] = None,
    lat: Optional[float] = None,
    lon: Optional[float] = None,
    date: Optional[DateLike] = None,
    altitude_m: Optional[float] = None,
    model: Optional[str] = None,
    as_pandas: Optional[bool] = None,
) -> Tuple[Any, List[Dict[str, Any]]]:
    """The definitive survey: ``magfix survey`` without files. Positions
    (TVD, north, east), dogleg severity and, under an ISCWSA/OWSG error
    model, the positional uncertainty of every station.

    Args:
        data: The stations: a DataFrame (or dict of arrays) with ``md``,
            ``inc``, ``azi`` (or ``inc_deg``, ``azi_deg``), or the frame
            :func:`correct` returns (recognised by its columns: the
            readings of each station are reduced to one station, and the
            positions are computed from the corrected and from the raw
            azimuth); or the path (``str`` or ``os.PathLike``) of a station
            CSV, a ``magfix correct`` output or a WITSML 1.4.1 trajectory.
            A frame's columns are read directly (float64 without copying,
            others as the text cells its CSV would hold), with the
            command's rules and messages for its CSV: every float exactly,
            row ``i`` named as line ``i + 2``.
        correct_summary: For ``tool_code="auto"`` on a correct output: the
            ``summaries`` :func:`correct` returned, or the path of its
            ``--summary`` JSON (which correction each group had).
        md_unit: ``"m"`` or ``"ft"``: the length unit of md (and of TVD,
            north, east, the tie-on; covariances in its square). Default: m,
            or the WITSML file's unit.
        azi_ref: ``"true"``, ``"grid"`` (needs ``grid_convergence_deg``) or
            ``"magnetic"`` (needs a declination): the input azimuths' north.
        md_column, inc_column, azi_column, group_by: The columns of md,
            inclination, azimuth and groups (``--md-column`` ...).
        delimiter: The field delimiter of a CSV file (one character or
            ``"tab"``).
        tool_code: An OWSG tool code, ``"auto"`` (the code of what was
            done: nothing ``MWD+SRGM``, an axial correction ``+AX``, Brooks
            MSA ``+MS``) or ``"none"`` (positions only). Default: auto with
            a declination, none without.
        error_model: The path of an error model of your own (the OWSG terms
            CSV layout); ``tool_code`` picks one of its codes.
        reference_quality: ``"srgm"``, ``"ifr1"`` or ``"ifr2"``, for
            ``tool_code="auto"``.
        gravity_mps2: Gravity for the weighting functions (default 9.80665).
        sigma: Standard deviations of the ellipse columns (default 2).
        tie_on: ``(md, tvd, north, east)`` of the tie-on point.
        vs_azimuth_deg: Adds the vertical section ``vs`` along this (true)
            azimuth.
        field_nt, dip_deg, declination_deg, grid_convergence_deg, lat, lon,
            date, altitude_m, model: The reference field, as for
            :func:`correct`.
        as_pandas: A DataFrame (default when pandas is installed) or a dict
            of arrays (``False``).

    Returns:
        ``(frame, summaries)``: one row per station in md order, per group,
        with the command's output columns (``md, inc_deg, azi_deg, tvd,
        north, east, dls_deg_30m`` or ``dls_deg_100ft``, ``vs``; with an
        error model ``cov_nn`` ... ``ellipse_azi_deg, tool_code, qc``; from
        a correct output ``tvd_raw, north_raw, east_raw, shift``) holding
        the float64s before the command's formatting; ``summaries`` the
        list of ``--summary``'s JSON.

    Raises:
        MagfixError: Bad data or a refusal, with the command's message
            (the arguments' names for its flags: ``tool_code`` for
            ``--tool-code``) and, where the error is at a place of the
            data, ``line``, ``row`` (``line - 2``, the frame's row) and
            ``column`` (for a WITSML file, the element: ``md``, ``incl``
            ...), taken from the error itself; ValueError: a
            bad argument or combination; TypeError: an argument of the
            wrong type.

    Example:
        >>> import pandas as pd, magfix
        >>> st = pd.DataFrame({"md": [0.0, 100.0, 200.0], "inc": [0.0, 10.0, 20.0], "azi": [0.0, 45.0, 45.0]})
        >>> out, summaries = magfix.survey(st)
        >>> round(float(out["tvd"].iloc[-1]), 3), summaries[0]["stations"]
        (195.963, 3)
    """
    import os

    o = _options(
        md_unit=md_unit, azi_ref=azi_ref, md_column=md_column, inc_column=inc_column,
        azi_column=azi_column, group_by=group_by, delimiter=delimiter, tool_code=tool_code,
        reference_quality=reference_quality, gravity_mps2=gravity_mps2, sigma=sigma,
        vs_azimuth_deg=vs_azimuth_deg, field_nt=field_nt, dip_deg=dip_deg,
        declination_deg=declination_deg, grid_convergence_deg=grid_convergence_deg, lat=lat,
        lon=lon, altitude_m=altitude_m, model=model,
    )
    o["date"] = _date_text(date)
    if tie_on is not None:
        try:
            o["tie_on"] = [float(v) for v in tie_on]
        except (TypeError, ValueError):
            raise TypeError("tie_on: expected 4 numbers (md, tvd, north, east)") from None
    frame, path = None, None
    if isinstance(data, (str, os.PathLike)):
        path = os.fspath(data)
        name = path
    else:
        # The columns the command would read from the frame's CSV, handed
        # over as they are (float64 without copying; the others as the
        # CSV's text cells): the same values and the same errors.
        table = _Table(data)
        need = _magfix.survey_columns(
            table.names, o.get("md_column"), o.get("inc_column"), o.get("azi_column"),
            o.get("group_by"),
        )
        columns = []
        if need is not None:
            columns = [(i, table.numbers(i)) for i in need["numbers"]]
            columns += [(i, table.cells(i)) for i in need["texts"]]
        frame = (table.names, table.nrows, columns)
        name = "data"
    if correct_summary is not None:
        if isinstance(correct_summary, (str, os.PathLike)):
            o["correct_summary_path"] = os.fspath(correct_summary)
        else:
            o["correct_summary_text"] = _json.dumps(correct_summary)
    if error_model is not None:
        if not isinstance(error_model, (str, os.PathLike)):
            raise TypeError(f"error_model: expected a path, got {type(error_model).__name__}")
        o["error_model_path"] = os.fspath(error_model)
    r = _magfix.survey(name, frame, path, **o)
    columns = {n: (v if isinstance(v, _np.ndarray) else _np.asarray(v, dtype=object))
               for n, v in r["columns"]}
    summaries = _json.loads(r["summaries"])
    if as_pandas is False:
        return columns, summaries
    try:
        import pandas as pd
    except ImportError:
        if as_pandas:
            raise
        return columns, summaries
    return pd.DataFrame(columns), summaries
