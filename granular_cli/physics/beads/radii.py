"""Today's chain (docs/MODEL.md §1): N beads of one material whose radii are i.i.d. uniform in
[R, alpha R], the walls' spheres drawn with them; realization i draws from
``default_rng(SeedSequence([seed, i]))``, so its numbers depend only on (seed, i), never on
which or how many other realizations run, or where.

From the radii, in units of the mean radius R~ = (alpha + 1) R / 2 (r_n = R_n / R~): the
masses m'_n = r_n^3 and the Hertz factors a_n = sqrt(2 r_{n-1} r_n / (r_{n-1} + r_n)) (the
contact of two beads of radii R_{n-1}, R_n against two of the mean radius).
"""

from __future__ import annotations

import numpy as np

from ..chain import powers
from .base import Beads

NAME = "radii"


def draw_radii(N: int, alpha: float, seed: int, realization: int) -> np.ndarray:
    """Radii of beads 0..N+1 in units of R, i.i.d. uniform in [1, alpha].

    Realization i draws from ``default_rng(SeedSequence([seed, i]))``: the numbers depend only
    on (seed, i), never on which or how many other realizations run, or where.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, realization]))
    return 1.0 + (alpha - 1.0) * rng.random(N + 2)


def from_radii(radii: np.ndarray, alpha: float) -> Beads:
    """The beads of these radii (units of R; beads 0..N+1) of a chain of spread alpha."""
    radii = np.asarray(radii, dtype=np.float64)
    r = radii / (0.5 * (alpha + 1.0))  # R_n / R~
    a = np.zeros(r.size)
    # a_n = sqrt(R_{n-1} R_n / (R_{n-1} + R_n)) / sqrt(R~/2), contact n = 1..N+1
    a[1:] = np.sqrt(2.0 * r[:-1] * r[1:] / (r[:-1] + r[1:]))
    return Beads(radii, 1.0 / powers(r, 3.0), a)


def draw(N: int, alpha: float, seed: int, realization: int) -> Beads:
    """Realization ``realization``'s beads."""
    return from_radii(draw_radii(N, alpha, seed, realization), alpha)
