"""The errors granchain raises with one-line messages (light: no numba, no xarray).

Every error meant for the user derives from ``GranchainError`` and carries its exit code (the
user guide's table, names.py); the CLI has one handler that prints ``error: <message>`` and
exits with it.  Anything else escaping is a bug (exit 1, with its traceback).
"""

from .names import EXIT_BAD_INPUT, EXIT_BUG


class GranchainError(Exception):
    """A failure with a one-line message for the user; ``exit_code`` is what the CLI returns."""

    exit_code = EXIT_BUG


class AnalysisError(GranchainError, ValueError):
    """Input that cannot be analyzed; ``str(err)`` is one line."""

    exit_code = EXIT_BAD_INPUT
