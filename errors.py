"""The tool's own error type: bad input that the user can fix."""


class InputError(ValueError):
    """Bad input (file, signal, argument or geometry) with a one-line message naming the fix.

    The command line prints the message and exits with code 2, never a traceback.
    """


class ColumnNotFound(InputError):
    """A ``--column`` the file does not hold (a column, variable or channel)."""
