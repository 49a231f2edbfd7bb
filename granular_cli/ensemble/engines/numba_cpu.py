"""The numba CPU engine: each job through the stage loop (integrators.integrate), one after
the other.  Bit-identical across x86-64 machines with FMA (the user guide, "Long runs": the
kernels use IEEE arithmetic without fast-math, the chain's powers the C library's pow).  Its
kernels load on first use, so that naming an engine (the spec's integration.engine) loads no
numba."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .base import Engine, Job


#: a scene with nothing besides the contacts and fixed walls (integrators.Scene)
NO_SCENE = (np.zeros(0), np.zeros(0), np.zeros(2))


class NumbaCPU(Engine):
    name = "numba-cpu"
    bit_identical = True
    batch = 1

    @property
    def advance_one(self):
        """One job: the stage loop itself, called with Job's fields (no Python in between)."""
        from ...numerics.integrators import integrate_plain

        return integrate_plain

    def advance(self, jobs: Sequence[Job]) -> None:
        kernel = self.advance_one
        for j in jobs:
            kernel(j.stages, j.n_steps, j.dt, j.chain, j.u, j.p, j.scratch, j.window, j.watch,
                   j.dev, j.scene or NO_SCENE)
