"""What an engine is: a small interface between the stepper and the kernels.

A ``Job`` is one realization's share of an advance: the stage table, the steps, dt, the chain
and its state, as the stage loop takes them (integrators.integrate: plain tuples).  An engine
advances a sequence of jobs in place.  One that advances several realizations at once (a GPU
engine) gets them as one call of ``advance`` with ``batch`` of them; the CPU engine takes them
one after the other.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np


class Job(NamedTuple):
    """One realization's advance by ``n_steps`` steps of ``dt`` (the stage loop's arguments,
    integrators.integrate): ``chain`` the kernel tuple (chain.ChainArrays as a plain tuple),
    ``u``, ``p`` the state (changed in place), ``scratch``, ``window``, ``watch``, ``dev`` and
    ``scene`` the stage loop's tuples (integrators.Window, Watch, forces.Deviation, Scene)."""

    stages: tuple
    n_steps: int
    dt: float
    chain: tuple
    u: np.ndarray
    p: np.ndarray
    scratch: tuple
    window: tuple
    watch: tuple
    dev: tuple
    scene: tuple = ()


class Engine:
    """An engine: ``name``; ``bit_identical``: its numbers are the same bits on every machine
    it runs on (and equal to every other bit-identical engine's), so identity.py leaves it out
    of the hashes; ``batch``: the realizations it advances at once, at best."""

    name = ""
    bit_identical = True
    batch = 1

    def advance(self, jobs: Sequence[Job]) -> None:
        """Advance every job in place."""
        raise NotImplementedError

    def advance_one(self, *job) -> None:
        """Advance one job, given as Job's fields (the stepper's call: no tuple to build where
        an engine runs one realization at a time, see NumbaCPU)."""
        self.advance((Job(*job),))
