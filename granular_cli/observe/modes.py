"""Mode space (docs/MODES.md): the state projected on the normal modes of the realization's
linearized chain.  ``observe.modes`` asks for two rows: the modal energies E_k of every mode at
its times (with the frequencies omega_k), and at every log-spaced sample the spectral entropy S
and the effective fraction of modes xi = e^S / N.

The modes of a realization are computed once per attempt (granular_cli.modes.basis, kept while
its chain lives): a dense V of N^2 doubles, O(N^2) to compute; every projection is O(N^2)."""

from __future__ import annotations

from typing import List

import numpy as np
from pydantic import Field

from ..ensemble.schedule import to_steps
from ..interface.sections import Section
from .base import IN_ENERGY, IN_TIME, NORMALIZED_ENERGY, NORMALIZED_TIME, Observable, Variable
from .base import check_times


class ModesSpec(Section):
    """Mode space: E_k of every normal mode at ``times``; S and xi at every sample."""

    times: List[float] = Field(min_length=1, description="times of the modal energies E_k")


def _no_spectrum(spec) -> None:
    if not spec.linear_spectrum:
        raise ValueError("observe.modes: chain.precompression: false (F = 0, the sonic vacuum) "
                         "has no linear spectrum, hence no modes; use F > 0")


class ModeEnergy(Observable):
    """E_k = (Pi_k^2 + omega_k^2 Q_k^2) / 2 of every mode at the times of observe.modes, and
    the realization's frequencies omega_k."""

    name = "mode_energy"
    section = "modes"
    Section = ModesSpec
    dump_when_absent = False  # added after 0.3.0: earlier specs keep their text and hash
    schedule = "modes"
    size_key = "observe.modes.times"

    def check(self, spec):
        _no_spectrum(spec)
        check_times(self.section, spec.observe.modes.times, spec.integration.t_max)

    def schedule_steps(self, spec, dt, n_steps):
        return to_steps(spec.observe.modes.times, dt, n_steps)

    def variables(self, spec):
        return (
            Variable("mode_frequency", ("realization", "mode"), "1",
                     "normal-mode frequency omega_k of the linearized chain, ascending, in "
                     "units of the normalized frequency omega_c (1/s: times 1/time_unit_s)"),
            Variable("mode_energy", ("realization", "mode_time", "mode"), NORMALIZED_ENERGY,
                     "modal energy E_k = (Pi_k^2 + omega_k^2 Q_k^2) / 2, Q = V^T M^1/2 u, "
                     "Pi = V^T M^-1/2 p" + IN_ENERGY),
        )

    def shapes(self, spec, sched):
        N = spec.chain.N
        return {"mode_frequency": (N,), "mode_energy": (sched.modes.size, N)}

    def allocate(self, spec, sched, chain):
        from ..physics.modes import basis

        out = super().allocate(spec, sched, chain)
        out["mode_energy"][:] = np.nan
        out["mode_frequency"][:] = basis(chain).omega
        return out

    def record(self, obs, out, j):
        from ..physics.modes import basis

        out["mode_energy"][j] = basis(obs.chain).energies(obs.u, obs.p)

    def coords(self, spec, sched, present):
        return {"mode_time": ("mode_time", sched.modes * sched.dt,
                              "time of the modal energies" + IN_TIME, NORMALIZED_TIME),
                "mode": ("mode", np.arange(1, spec.chain.N + 1),
                         "normal mode index k (1..N, increasing frequency)", "1")}

    def work_bytes(self, spec):
        from ..physics.modes import basis_bytes

        return basis_bytes(spec.chain.N) + 2 * 8 * spec.chain.N  # V, and (Q, Pi) of a sample

    @property
    def reducers(self):
        from ..analysis.modes import reduce_mode_energy
        return (reduce_mode_energy,)


class ModeEntropy(Observable):
    """S = -sum eps_k ln eps_k (eps_k = E_k / sum E) and xi = e^S / N at every sample (the
    basis is the one ModeEnergy holds: no memory of its own)."""

    name = "mode_entropy"
    section = "modes"
    Section = ModesSpec
    dump_when_absent = False
    schedule = "samples"

    def variables(self, spec):
        d = ("realization", "time")
        return (
            Variable("spectral_entropy", d, "1", "spectral entropy S = -sum_k eps_k ln eps_k, "
                     "eps_k = E_k / sum E: 0 for one mode, ln N for equal shares"),
            Variable("mode_fraction", d, "1", "effective fraction of modes xi = e^S / N "
                     "(e^(gamma - 1) = 0.655 at equipartition)"),
        )

    def shapes(self, spec, sched):
        return {n: (sched.samples.size,) for n in ("spectral_entropy", "mode_fraction")}

    def allocate(self, spec, sched, chain):
        return {n: np.full(sched.samples.size, np.nan)
                for n in ("spectral_entropy", "mode_fraction")}

    def record(self, obs, out, j):
        from ..physics.modes import basis, fraction_of_entropy, spectral_entropy

        E = basis(obs.chain).energies(obs.u, obs.p)
        S = spectral_entropy(E)
        out["spectral_entropy"][j] = S
        out["mode_fraction"][j] = fraction_of_entropy(S, E.size)

    @property
    def reducers(self):
        from ..analysis.modes import reduce_mode_fraction
        return (reduce_mode_fraction,)
