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
        if not spec.linear_spectrum:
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
        from ..physics.modes import choose_mode

        k, w = choose_mode(chain, spec.excitation.mode, spec.excitation.frequency)
        return {"excited_mode": np.array(float(k)), "excited_frequency": np.array(w)}


class ExcitedSite(Observable):
    """Per realization, with excitation.overlap: the bead of the drawn chain that was chosen
    (and turned to n0 = N//2) and the share of its linear energy in the band of modes."""

    name = "excited_site"

    def active(self, spec) -> bool:
        return spec.excitation.overlap is not None

    def check(self, spec):
        if not spec.linear_spectrum:
            raise ValueError("excitation.overlap: chain.precompression: false (F = 0) has no "
                             "linear spectrum to choose a bead by; use F > 0 or "
                             "excitation.site")

    def variables(self, spec):
        return (
            Variable("site_drawn", ("realization",), "1",
                     "the excited bead's index in the realization's drawn chain (turned to "
                     "n0 = N//2: excitation.overlap)"),
            Variable("site_band_share", ("realization",), "1",
                     "share of the excitation's linear energy in the band of the highest-"
                     "frequency modes (excitation.overlap.band)"),
        )

    def allocate(self, spec, sched, chain):
        n, share = chain.turned
        return {"site_drawn": np.array(float(n)), "site_band_share": np.array(share)}


class ExcitationAmplitude(Observable):
    """Per realization, with excitation.energy: the amplitude that gives the initial state
    that energy (initial.solve_amplitude)."""

    name = "excitation_amplitude"

    def active(self, spec) -> bool:
        return spec.excitation.energy is not None

    def variables(self, spec):
        kind = spec.excitation.kind if spec is not None else "displacement"
        what = {"displacement": "displacement u of bead n0, normalized (delta~)",
                "momentum": "velocity du/dt of bead n0, normalized (delta~ omega_c)",
                "mode": "largest bead displacement of the mode, normalized (delta~)"}[kind]
        return (Variable("excitation_amplitude", ("realization",), "1",
                         f"the amplitude that gives the initial state excitation.energy: "
                         f"{what}"),)

    def start(self, spec, out, chain, u, p):
        """Read from the initial state, which holds the solved amplitude a exactly: u_n0 = a
        after a displacement, max_n u_n = a of a mode (its shape's largest entry is +1); a
        kick's a = sqrt(2 E / m'_n0) is closed-form (excite.amplitude_for_energy)."""
        kind = spec.excitation.kind
        if kind == "displacement":
            a = u[spec.site]
        elif kind == "mode":
            a = u.max()
        else:
            from ..physics.excite import amplitude_for_energy

            a = amplitude_for_energy(kind, chain, spec.site, spec.excitation.energy)
        out["excitation_amplitude"] = np.array(float(a))
