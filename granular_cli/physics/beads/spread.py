"""The paper's disorder split in two (docs/MODEL.md §8), drawn as radii.py draws today's radii
(the same numbers for the same seed and realization):

- ``masses``: each bead's mass that of its drawn radius, m'_n = r_n^3 (a mass ratio up to
  alpha^3), every contact that of two beads of the mean radius (a_n = 1): the densities stand in
  for the sizes, and every bead has the mean radius;
- ``contacts``: each contact that of its two drawn radii, as today's, every mass that of the
  mean bead (m'_n = 1).

With ``radii`` (both parts) they tell which of the paper's results its masses carry and which
its contacts.
"""

from __future__ import annotations

import numpy as np

from .base import Beads
from .radii import draw as draw_radii_beads


def masses(N: int, alpha: float, seed: int, realization: int) -> Beads:
    b = draw_radii_beads(N, alpha, seed, realization)
    mean = 0.5 * (alpha + 1.0)
    return Beads(np.full(N + 2, mean), b.invm, np.r_[0.0, np.ones(N + 1)])


def contacts(N: int, alpha: float, seed: int, realization: int) -> Beads:
    b = draw_radii_beads(N, alpha, seed, realization)
    return Beads(b.radii, np.ones(N + 2), b.a)
