"""What a realization starts from: its chain (the radii drawn from its own seed) and its
initial state (the excitation of spec.excitation: one bead n0, or one normal mode of the
linearized chain, docs/MODES.md).  No I/O, no kernels."""

from __future__ import annotations

import dataclasses
import functools
from typing import Optional

import numpy as np

from . import excite
from .assemble import assemble
from .beads import KINDS, draw as draw_beads
from .boundaries import FIXED
from .build import Chain, build_chain, draw_radii
from ..interface.spec import RunSpec, SpecError


def make_chain(spec: RunSpec, realization: int) -> Chain:
    """Realization ``realization`` of the spec's chain: its beads from SeedSequence([seed, i])
    (physics/beads/: chain.beads, absent today's radii).  With excitation.overlap, the radii
    turned (turned_site) so that the bead it chooses is
    n0 = N//2."""
    c = spec.chain
    form = spec.law.form_for(c.precompression)
    ov = spec.excitation.overlap
    if ov is None:  # the spec's kind of chain (physics/beads/; absent: today's radii)
        return assemble(draw_beads(c, spec.ensemble.seed, realization), form, FIXED)
    kind = KINDS["radii"]  # the spec allows the overlap turn for this kind alone
    turned = turned_site(spec, realization)
    radii = kind.draw_radii(c.N, c.alpha, spec.ensemble.seed, realization)
    radii[1:-1] = np.roll(radii[1:-1], spec.site - turned[0])
    return dataclasses.replace(assemble(kind.from_radii(radii, c.alpha), form, FIXED),
                               turned=turned)


@functools.lru_cache(maxsize=8)
def _turned(N: int, alpha: float, seed: int, realization: int, band: float, pick: str,
            within: int, kind: str) -> tuple[int, float]:
    from .build import HARMONIC
    from .modes import overlap_site

    chain = build_chain(draw_radii(N, alpha, seed, realization), alpha, HARMONIC)
    return overlap_site(chain, max(1, N // 2), within, band, pick, kind)


def turned_site(spec: RunSpec, realization: int) -> tuple[int, float]:
    """excitation.overlap: (n, share) of realization i's drawn chain: the bead chosen among
    N//2 +- within by its share of linear energy in the top band of modes (modes.overlap_site;
    the harmonic chain's modes, which every model with F > 0 shares).  make_chain turns the
    beads 1..N cyclically by N//2 - n, so that bead n becomes n0 = N//2 with its
    neighbourhood; the walls keep their radii.  Computed once per realization and process."""
    c, ov = spec.chain, spec.excitation.overlap
    return _turned(c.N, c.alpha, spec.ensemble.seed, realization, ov.band, ov.pick, ov.within,
                   spec.excitation.kind)


def excited_mode(spec: RunSpec, chain: Chain) -> Optional[tuple[int, float]]:
    """(k, omega_k) of a mode excitation for this chain (excitation.mode, or the mode nearest
    excitation.frequency), None for a site excitation.  SpecError (one line) where the
    frequency lies outside this realization's spectrum."""
    ex = spec.excitation
    if ex.kind != "mode":
        return None
    from .modes import choose_mode

    try:
        return choose_mode(chain, ex.mode, ex.frequency)
    except ValueError as exc:
        raise SpecError(str(exc)) from None


def initial_state(spec: RunSpec, chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Displacement: u_{n0} = u; momentum: du_{n0}/dt = u-dot (p = m du/dt); all else 0.
    Mode k: u = a phi_k / max_n |phi_{k,n}| (its largest entry +a), p = 0.  With
    excitation.energy, the amplitude that gives the state that energy (solve_amplitude)."""
    ex = spec.excitation
    shape = _shape(spec, chain)  # a mode's shape, found once for the solve and the state
    a = ex.amplitude if ex.energy is None else solve_amplitude(spec, chain, shape)
    return excite.state(ex.kind, chain, spec.site, a, shape)


def _shape(spec: RunSpec, chain: Chain) -> Optional[np.ndarray]:
    if spec.excitation.kind != "mode":
        return None
    from .modes import mode_shape

    return mode_shape(chain, excited_mode(spec, chain)[0])[1]


def solve_amplitude(spec: RunSpec, chain: Chain, shape: Optional[np.ndarray] = None) -> float:
    """excitation.energy: the amplitude whose initial state has that total energy under the
    spec's model (excite.amplitude_for_energy; ``shape``: a mode's, if already found);
    SpecError (one line) where none has."""
    ex = spec.excitation
    if shape is None:
        shape = _shape(spec, chain)
    try:
        return excite.amplitude_for_energy(ex.kind, chain, spec.site, ex.energy, shape)
    except ValueError as exc:
        raise SpecError(f"excitation.energy {ex.energy:g}: {exc} under model {spec.model}; "
                        f"choose a smaller energy or another model") from None


def support(u: np.ndarray, p: np.ndarray) -> tuple[int, int]:
    """[lo, hi]: the first and last bead of 1..N where u or p is not 0 (the window of the
    stepper starts there: it grows only from where motion is); (1, 1) for a state at rest."""
    moving = np.flatnonzero((u[1:-1] != 0.0) | (p[1:-1] != 0.0)) + 1
    return (int(moving[0]), int(moving[-1])) if moving.size else (1, 1)


def check_excitation(spec: RunSpec) -> None:
    """Before any work: a mode excitation by frequency must lie inside the spectrum of every
    realization, and excitation.energy must be reachable in every realization (SpecError,
    one line, naming the first that fails)."""
    ex = spec.excitation
    if ex.kind == "mode" and ex.frequency is not None:
        from .modes import band_edges

        for i in range(spec.ensemble.realizations):
            w1, wN = band_edges(make_chain(spec, i))
            if not w1 <= ex.frequency <= wN:
                raise SpecError(f"excitation.frequency {ex.frequency:g} lies outside the "
                                f"spectrum [{w1:.6g}, {wN:.6g}] of realization {i}; choose a "
                                f"frequency inside every realization's, or excitation.mode")
    if ex.energy is not None:
        for i in spec.ensemble.indices:
            try:
                solve_amplitude(spec, make_chain(spec, i))
            except SpecError as exc:
                raise SpecError(f"realization {i}: {exc}") from None
