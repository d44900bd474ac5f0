"""Type stubs of the magfix package (see the docstrings in __init__.py)."""

import datetime
from typing import Any, Dict, List, Optional, Tuple, TypeVar, Union


from ._errors import MagfixError as MagfixError, MagfixWarning as MagfixWarning

__all__ = ["ADDED_COLUMNS", "MagfixError", "MagfixWarning", "correct", "qc", "reference", "simulate", "survey"]

#: The columns correct() appends, in order.
ADDED_COLUMNS: Tuple[str, ...]

DateLike = Union[str, datetime.date]
#: A pandas DataFrame or a mapping of column names to 1-D arrays.
Data = TypeVar("Data", bound=Any)
Summary = Dict[str, Any]

def correct(
    data: Data,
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
) -> Tuple[Data, List[Summary]]:
    """Corrects a survey (``magfix correct``): the frame with the added
    columns, and one summary dict per group."""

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
) -> List[Summary]:
    """The QC summaries of a survey (``magfix qc --format json``)."""

def reference(
    lat: float,
    lon: float,
    date: DateLike,
    altitude_m: float = 0.0,
    model: Optional[str] = None,
) -> Dict[str, Any]:
    """A geomagnetic model's field (``magfix reference --format json``)."""

def simulate(
    kind: str, *, as_pandas: Optional[bool] = None, **params: Any
) -> Tuple[Any, Any, Dict[str, Any]]:
    """A synthetic survey (``magfix simulate rotation|well``): the readings,
    the truth row by row, and the injected parameters. ``params`` are the
    command's options (``seed``, ``field_nt``, ``hard_iron_nt``,
    ``inc_deg``, ``azimuths_deg``, ``stations``, ...), with its defaults."""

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
) -> Tuple[Any, List[Summary]]:
    """The definitive survey (``magfix survey``): one row per station with
    positions and, under an error model, their uncertainty; the summaries."""
