"""Errors with one-line messages that light modules raise and catch (no numba, no xarray)."""


class AnalysisError(ValueError):
    """Input that cannot be analyzed; ``str(err)`` is one line."""
