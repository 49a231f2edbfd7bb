"""The engines that advance a chain: the seam under the stepper (stepper.Stepper calls its
engine, never a kernel).  Today one, the numba CPU engine (numba_cpu.py); an engine declares
whether its numbers are bit-identical across machines (identity.py hashes an engine that is
not by its name, so that its realizations are never mixed with another's) and how many
realizations it advances at once (its ``batch``: the driver groups them so, backends.py).
Naming an engine loads no numba: its kernels load on its first advance."""

from __future__ import annotations

from .base import Engine, Job
from .numba_cpu import NumbaCPU

#: every engine by name; DEFAULT advances every run
ENGINES = {e.name: e for e in (NumbaCPU(),)}
DEFAULT = ENGINES["numba-cpu"]


def engine_of(spec) -> Engine:
    """The engine that advances a spec's realizations (integration.engine; the numba CPU
    engine where absent)."""
    name = spec.integration.engine
    return DEFAULT if name is None else get_engine(name)


def get_engine(name: str) -> Engine:
    """The engine of this name; ValueError (one line) naming those allowed."""
    try:
        return ENGINES[name]
    except KeyError:
        raise ValueError(f"engine '{name}' is unknown; allowed: {', '.join(ENGINES)}") from None


__all__ = ["DEFAULT", "ENGINES", "Engine", "Job", "NumbaCPU", "engine_of", "get_engine"]
