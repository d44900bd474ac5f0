"""The compiled part of the package (private: use the magfix module)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Column = Union[npt.NDArray[np.float64], List[str]]
Labels = Tuple[npt.NDArray[np.int64], List[str]]

#: The columns `magfix correct` appends, in order (the CLI's own list).
ADDED_COLUMNS: List[str]
#: Every option a warning can name: (field, the command's flag, the keyword).
WARNING_OPTIONS: List[Tuple[str, str, str]]

def columns(names: List[str], group_by: Optional[str] = None) -> Dict[str, Any]:
    """The header rules: indices of the required, station, md and group columns."""

def correct(
    names: List[str],
    readings: Sequence[Column],
    md: Optional[Column] = None,
    station: Optional[Labels] = None,
    group: Optional[Labels] = None,
    *,
    group_by: Optional[str] = None,
    check_clash: bool = True,
    **options: Any,
) -> Dict[str, Any]:
    """Corrects the columns: added columns, qc codes and texts, summaries JSON."""

def reference(
    lat: float, lon: float, date: str, altitude_m: float = 0.0, model: Optional[str] = None
) -> str:
    """The JSON of ``magfix reference --format json``."""

def simulate(kind: str, params: Dict[str, Any]) -> Dict[str, Any]:
    """``magfix simulate``: groups, readings and truth columns, params JSON."""

def survey_columns(
    names: List[str], md_column: Optional[str] = None, inc_column: Optional[str] = None,
    azi_column: Optional[str] = None, group_by: Optional[str] = None,
) -> Optional[Dict[str, List[int]]]:
    """The columns of a survey frame read as numbers and as texts (None: the
    header is refused, which ``survey`` raises)."""

def survey(
    input_name: str,
    frame: Optional[Tuple[List[str], int, List[Tuple[int, Column]]]] = None,
    input_path: Optional[str] = None,
    **options: Any,
) -> Dict[str, Any]:
    """``magfix survey`` on a frame's columns or a file: the output columns
    and the summaries JSON."""
