"""What a kind of chain draws: one realization's beads, before a law gives them their
coefficients and a boundary holds their ends."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Beads:
    """Beads 0..N+1 of one realization (0 and N+1 the walls' spheres), normalized
    (docs/MODEL.md §2): ``radii`` R_n / R, ``invm`` 1/m'_n (the walls' too, before the
    boundary sets theirs), ``a`` the Hertz factors a_n = A_n / A~ of contacts 1..N+1 (index 0
    unused)."""

    radii: np.ndarray
    invm: np.ndarray
    a: np.ndarray

    @property
    def N(self) -> int:
        return self.radii.size - 2
