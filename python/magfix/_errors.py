"""The exceptions and warnings of magfix."""

from __future__ import annotations

from typing import Optional

__all__ = ["MagfixError", "MagfixWarning"]


class MagfixError(ValueError):
    """Bad survey data, or a method refusing the data.

    The message is the one the ``magfix`` command prints for the same data
    written as CSV (without the file name): it names the line — the line
    the row has in that CSV, whose header is line 1 — and the column.

    Attributes:
        message: The message.
        row: The 0-based position of the row concerned in the data, or
            ``None`` (an error about the columns, or about a whole group).
        line: The line of that row in the data written as CSV with its
            header on line 1 (``row + 2``), 1 for an error about the
            header, or ``None``.
        column: The name of the column concerned, or ``None``. For an
            all-zero G or B reading, the three columns joined by ``", "``;
            for a WITSML file given to :func:`magfix.survey`, the element
            (``md``, ``incl``, ``azi`` ...).
    """

    def __init__(
        self,
        message: str,
        row: Optional[int] = None,
        line: Optional[int] = None,
        column: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.row = row
        self.line = line
        self.column = column


class MagfixWarning(UserWarning):
    """A condition a user should know about, as the ``magfix`` command
    prints it on standard error (``group 'G': ...``), with the options it
    names spelled as this package's keyword arguments (``split_runs`` for
    ``--split-runs``, ``(shared_interference=True)`` for
    ``(--shared-interference)``). The same sentences, in the command's
    words, are in each summary's ``warnings`` list."""
