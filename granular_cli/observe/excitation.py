"""The excited mode of a mode excitation (``excitation.kind: mode``, docs/MODES.md): its index
k and frequency omega_k in each realization (chosen by excitation.mode, or as the mode nearest
excitation.frequency in that realization's spectrum)."""

from __future__ import annotations

import numpy as np

from .base import Observable, Variable


class ExcitedMode(Observable):
    """Per realization: the mode the initial state is (k and omega_k)."""

    name = "excited_mode"

    def active(self, spec) -> bool:
        return spec.excitation.kind == "mode"

    def check(self, spec):
        ex, c = spec.excitation, spec.chain
        if spec.model == "hertz" and not c.precompression:
            raise ValueError("excitation.kind mode: chain.precompression: false (F = 0, the "
                             "sonic vacuum) has no linear spectrum; use F > 0 or another kind")
        if ex.mode is not None and not 1 <= ex.mode <= c.N:
            raise ValueError(f"excitation.mode must be in 1..N = 1..{c.N} (got {ex.mode})")

    def variables(self, spec):
        return (
            Variable("excited_mode", ("realization",), "1",
                     "index k of the excited normal mode (1..N, increasing frequency)",
                     fill=np.nan),
            Variable("excited_frequency", ("realization",), "1",
                     "frequency omega_k of the excited normal mode, in units of the "
                     "normalized frequency omega_c (1/s: times 1/time_unit_s)"),
        )

    def allocate(self, spec, sched, chain):
        from ..modes import choose_mode

        k, w = choose_mode(chain, spec.excitation.mode, spec.excitation.frequency)
        return {"excited_mode": np.array(float(k)), "excited_frequency": np.array(w)}
