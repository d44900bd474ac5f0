from typing import Any, Dict, List, Tuple, Union

import numpy as np
import numpy.typing as npt

class Table:
    """The columns of the input, by position, whatever its kind."""
    kind: str
    names: List[str]
    nrows: int
    data: Any
    def __init__(self, data: Any) -> None: ...
    def numbers(self, i: int) -> Union[npt.NDArray[np.float64], List[str]]: ...
    def labels(self, i: int) -> Tuple[npt.NDArray[np.int64], List[str]]: ...
    def with_columns(self, added: Dict[str, Any]) -> Any: ...
