"""The initial state of a single-bead or single-mode excitation at a given amplitude, and
the amplitude that gives it a given total energy (excitation.energy).  Plain numpy over a
chain: no spec, no I/O (initial.py reads the spec and calls these)."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .build import Chain

#: the largest amplitude amplitude_for_energy tries (normalized)
MAX_AMPLITUDE = 1e6


def state(kind: str, chain: Chain, n0: int, a: float,
          shape: Optional[np.ndarray] = None) -> tuple[np.ndarray, np.ndarray]:
    """(u, p) over beads 0..N+1.  Displacement: u_{n0} = a; momentum: du_{n0}/dt = a (p = m'
    a); mode: u = a shape (the mode's displacement shape, largest entry +1), p = 0; drive:
    the chain at rest (the wall moves)."""
    u = np.zeros(chain.N + 2)
    p = np.zeros(chain.N + 2)
    if kind == "displacement":
        u[n0] = a
    elif kind == "momentum":
        p[n0] = a / chain.invm[n0]
    elif kind == "mode":
        u[:] = a * shape
    # a drive: the chain at rest, the left wall moves (boundaries.DrivenWall)
    return u, p


def amplitude_for_energy(kind: str, chain: Chain, n0: int, energy: float,
                         shape: Optional[np.ndarray] = None) -> float:
    """The amplitude a > 0 whose state (``state``) has total energy H = ``energy`` under the
    chain's law.  A kick: a = sqrt(2 E / m'_n0) exactly (H = m'_n0 a^2 / 2).  A displacement or
    a mode: H(a) grows from 0; from half the linear chain's amplitude the bracket grows by 5/4
    (a potential that turns down, fput4's, is not jumped over) and Brent's method finds the
    root to the rounding of a.  ValueError (one line) where H turns down before reaching the
    energy, or it would take an amplitude above MAX_AMPLITUDE."""
    from scipy.optimize import brentq

    from ..numerics.measures import total_energy

    E = float(energy)
    if kind == "momentum":
        return math.sqrt(2.0 * E * chain.invm[n0])
    u1, p1 = state(kind, chain, n0, 1.0, shape)

    def excess(a: float) -> float:
        return total_energy(chain, a * u1, a * p1) - E

    linear = 0.5 * float(np.sum(chain.K[1:] * np.diff(u1) ** 2))  # the linear chain's H(1)
    lo, hi = 0.0, 0.5 * math.sqrt(E / max(linear, 1e-300))
    below, last = excess(hi), -E
    while below < 0.0:
        if below <= last:
            raise ValueError(f"no amplitude reaches it (the potential turns down at a = "
                             f"{hi:.3g}: docs/STABILITY.md)")
        if hi > MAX_AMPLITUDE:
            raise ValueError(f"it needs an amplitude above {MAX_AMPLITUDE:g}")
        lo, last, hi = hi, below, 1.25 * hi
        below = excess(hi)
    # to the relative rounding of a (an absolute tolerance would leave tiny amplitudes coarse)
    return float(brentq(excess, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps,
                        maxiter=400))
