"""The tool's own error type: bad input that the user can fix."""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Bad input (file, signal, argument or geometry) with a one-line message naming the fix.

    The command line prints the message and exits with code 2, never a traceback.
    """


class ColumnNotFound(InputError):
    """A ``--column`` the file does not hold (a column, variable or channel)."""


class SeveralSignals(InputError):
    """A file of several signals read without a ``--column``: ``channels`` names each as
    ``--column`` takes it."""

    def __init__(self, message: str, channels: tuple[str, ...]) -> None:
        super().__init__(message)
        self.channels = channels


def missing_file(path: Path) -> InputError:
    """The refusal of a file that does not exist (``-``, standard input, is not read)."""
    if str(path) == "-":
        return InputError("- (standard input) is not read; save the recording to a file and give its name")
    return InputError(f"{path} does not exist; check the file name and folder")
