"""Reading the columns of a pandas DataFrame or a dict of NumPy arrays, and
putting the added columns back. No survey logic lives here: the header
rules, the parsing of cells and every number come from the Rust engine."""

from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Sequence, Tuple, Union

import numpy as np

try:  # pandas is optional: a dict of NumPy arrays needs none.
    import pandas as pd
except ImportError:  # pragma: no cover - exercised only without pandas
    pd = None

__all__ = ["Table"]


def _is_missing(x: Any) -> bool:
    """True for the values a data frame writes to CSV as an empty cell."""
    if x is None:
        return True
    if isinstance(x, float) and math.isnan(x):
        return True
    if pd is not None:
        try:
            return bool(pd.isna(x))
        except (TypeError, ValueError):
            return False
    return False


def _texts(values: Sequence[Any]) -> List[str]:
    """Each cell as the text a CSV of the frame would hold ("" if missing)."""
    return ["" if _is_missing(x) else str(x) for x in values]


class Table:
    """The columns of the input, by position, whatever its kind."""

    def __init__(self, data: Any) -> None:
        if pd is not None and isinstance(data, pd.DataFrame):
            self.kind = "pandas"
            names = list(data.columns)
            self.nrows = len(data)
        elif isinstance(data, Mapping):
            self.kind = "dict"
            names = list(data.keys())
            arrays = [np.asarray(v) for v in data.values()]
            for name, a in zip(names, arrays):
                if a.ndim != 1:
                    raise ValueError(
                        f"data: column {name!r} has {a.ndim} dimensions; each column must be 1-D"
                    )
            self.nrows = len(arrays[0]) if arrays else 0
            for name, a in zip(names, arrays):
                if len(a) != self.nrows:
                    raise ValueError(
                        f"data: column {name!r} has {len(a)} rows, column {names[0]!r} has {self.nrows}"
                    )
            self._arrays = arrays
        else:
            raise TypeError(
                "data: expected a pandas DataFrame or a dict of NumPy arrays, "
                f"got {type(data).__name__}"
            )
        for n in names:
            if not isinstance(n, str):
                raise TypeError(f"data: column names must be strings, got {n!r}")
        self.data = data
        self.names: List[str] = names

    def _column(self, i: int) -> Any:
        if self.kind == "pandas":
            return self.data.iloc[:, i]
        return self._arrays[i]

    def numbers(self, i: int) -> Union[np.ndarray, List[str]]:
        """Column ``i`` as float64 (NaN = empty cell), read without copying
        when it is float64 already, or as text cells when it is not
        numeric (the engine parses those as a file's cells)."""
        col = self._column(i)
        if self.kind == "pandas":
            dtype = col.dtype
            if dtype == np.float64:
                return np.ascontiguousarray(col.to_numpy())
            if pd.api.types.is_numeric_dtype(dtype) and not pd.api.types.is_bool_dtype(dtype):
                return np.ascontiguousarray(col.to_numpy(dtype=np.float64, na_value=np.nan))
            return _texts(col.to_numpy(dtype=object))
        a = col
        if a.dtype == np.float64:
            return np.ascontiguousarray(a)
        if a.dtype.kind in "iuf":
            return a.astype(np.float64)
        return _texts(a.astype(object))

    def cells(self, i: int) -> List[str]:
        """Column ``i`` as the text cells the frame's CSV would hold
        (``pandas.DataFrame.to_csv``): booleans ``true``/``false``, missing
        cells empty, anything else ``str``."""
        col = self._column(i)
        values = col.to_numpy(dtype=object) if self.kind == "pandas" else np.asarray(col, dtype=object)
        return [("true" if v else "false") if isinstance(v, (bool, np.bool_))
                else ("" if _is_missing(v) else str(v)) for v in values]

    def labels(self, i: int) -> Tuple[np.ndarray, List[str]]:
        """Column ``i`` as codes into its distinct texts (-1: empty cell)."""
        col = self._column(i)
        if pd is not None:
            codes, uniques = pd.factorize(col, use_na_sentinel=True)
            texts = [str(u) for u in uniques]
            return np.ascontiguousarray(codes, dtype=np.int64), texts
        values = list(_texts(np.asarray(col, dtype=object)))
        index: Dict[str, int] = {}
        codes = np.empty(len(values), dtype=np.int64)
        for k, v in enumerate(values):
            codes[k] = -1 if v == "" else index.setdefault(v, len(index))
        return codes, list(index)

    def with_columns(self, added: Dict[str, Any]) -> Any:
        """The input with ``added`` appended: a DataFrame with the input's
        index, or a new dict holding the input's arrays."""
        if self.kind == "pandas":
            extra = pd.DataFrame(added, index=self.data.index)
            return pd.concat([self.data, extra], axis=1)
        out = dict(self.data)
        out.update(added)
        return out

    def without_rows(self, frame: Any, drop: np.ndarray) -> Any:
        """``frame`` (from :meth:`with_columns`) without the rows where
        ``drop`` is true."""
        keep = ~np.asarray(drop, dtype=bool)
        if self.kind == "pandas":
            return frame[keep]
        return {k: np.asarray(v)[keep] for k, v in frame.items()}
