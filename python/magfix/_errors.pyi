from typing import Optional

class MagfixError(ValueError):
    """Bad survey data, or a method refusing the data."""
    message: str
    row: Optional[int]
    line: Optional[int]
    column: Optional[str]
    file: Optional[str]
    def __init__(
        self,
        message: str,
        row: Optional[int] = None,
        line: Optional[int] = None,
        column: Optional[str] = None,
        file: Optional[str] = None,
    ) -> None: ...

class MagfixWarning(UserWarning):
    """A warning the magfix command prints on standard error."""
