"""What a realization starts from: its chain (the radii drawn from its own seed) and its
initial state (the excitation of spec.excitation: one bead n0, or one normal mode of the
linearized chain, docs/MODES.md).  No I/O, no kernels."""

from __future__ import annotations

from typing import Optional

import numpy as np

from .chain import Chain, build_chain, draw_radii, model_code
from .spec import RunSpec, SpecError


def make_chain(spec: RunSpec, realization: int) -> Chain:
    """Realization ``realization`` of the spec's chain: radii from SeedSequence([seed, i])."""
    c = spec.chain
    radii = draw_radii(c.N, c.alpha, spec.ensemble.seed, realization)
    return build_chain(radii, c.alpha, model_code(spec.model, c.precompression))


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
    Mode k: u = a phi_k / max_n |phi_{k,n}| (its largest entry +a), p = 0."""
    u = np.zeros(chain.N + 2)
    p = np.zeros(chain.N + 2)
    n0, a = spec.site, spec.excitation.amplitude
    if spec.excitation.kind == "displacement":
        u[n0] = a
    elif spec.excitation.kind == "momentum":
        p[n0] = a / chain.invm[n0]
    else:
        from .modes import mode_shape

        k, _ = excited_mode(spec, chain)
        u[:] = a * mode_shape(chain, k)[1]
    return u, p


def support(u: np.ndarray, p: np.ndarray) -> tuple[int, int]:
    """[lo, hi]: the first and last bead of 1..N where u or p is not 0 (the window of the
    stepper starts there: it grows only from where motion is); (1, 1) for a state at rest."""
    moving = np.flatnonzero((u[1:-1] != 0.0) | (p[1:-1] != 0.0)) + 1
    return (int(moving[0]), int(moving[-1])) if moving.size else (1, 1)


def check_excitation(spec: RunSpec) -> None:
    """Before any work: a mode excitation by frequency must lie inside the spectrum of every
    realization (SpecError, one line, naming the first that fails)."""
    ex = spec.excitation
    if ex.kind != "mode" or ex.frequency is None:
        return
    from .modes import band_edges

    for i in range(spec.ensemble.realizations):
        w1, wN = band_edges(make_chain(spec, i))
        if not w1 <= ex.frequency <= wN:
            raise SpecError(f"excitation.frequency {ex.frequency:g} lies outside the spectrum "
                            f"[{w1:.6g}, {wN:.6g}] of realization {i}; choose a frequency "
                            f"inside every realization's, or excitation.mode")
