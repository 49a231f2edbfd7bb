"""The series every realization records at the log-spaced samples: m2, P, h_n0, H and the
relative energy error (Eqs. 6, 7 of the paper; docs/MODEL.md §6)."""

from __future__ import annotations

import numpy as np

from .base import IN_ENERGY, NORMALIZED_ENERGY, Observable, Variable
from ..physics.boundaries import boundary_of
from .drive import balance_names, has_balance


#: the relative energy error at the samples: the store's energy_error_max is its largest value
ENERGY_ERROR = "energy_error"
ENERGY_ERROR_LONG = "relative energy error |H(t) - H(0)| / H(0)"


class Series(Observable):
    """m2, P, h_n0, H and the energy error at the log-spaced samples."""

    name = "series"
    schedule = "samples"
    NAMES = ("m2", "participation", "center_energy", "energy", "energy_error")

    def variables(self, spec):
        d = ("realization", "time")
        if spec is not None and has_balance(spec):  # H fed by a drive, drained by dashpots
            h, err = balance_names(boundary_of(spec).moves, spec.dissipation is not None)
        else:
            h, err = "total energy H (the conserved Hamiltonian)", ENERGY_ERROR_LONG
        return (
            Variable("m2", d, "1", "second moment of the energy distribution, "
                                   "sum_n (n - n0)^2 h_n, in sites^2"),
            Variable("participation", d, "1",
                     "participation number P = 1 / sum_n h_n^2, in sites"),
            Variable("center_energy", d, "1",
                     "energy fraction h_n0 = E_n0 / E at the excited bead"),
            Variable("energy", d, NORMALIZED_ENERGY, h + IN_ENERGY),
            Variable(ENERGY_ERROR, d, "1", err),
        )

    def shapes(self, spec, sched):
        return {n: (sched.samples.size,) for n in self.NAMES}

    def allocate(self, spec, sched, chain):
        return {n: np.full(sched.samples.size, np.nan) for n in self.NAMES}

    def record(self, obs, out, j):
        esum, m2, P = obs.moments
        out["m2"][j], out["participation"][j] = m2, P
        out["center_energy"][j] = obs.E[obs.n0] / esum
        out["energy"][j] = obs.H
        out["energy_error"][j] = obs.error

    @property
    def reducers(self):
        from ..analysis.spreading import (reduce_beta, reduce_center_energy,
                                          reduce_energy_error, reduce_participation)
        return (reduce_beta, reduce_participation, reduce_center_energy, reduce_energy_error)
