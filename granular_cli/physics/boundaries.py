"""What holds the chain at its ends: beads 0 and N+1 (docs/MODEL.md §1).

Today's boundary is two fixed walls: beads 0 and N+1 are spheres of their own radii (drawn
with the chain, so their contacts with beads 1 and N are Hertz contacts of two radii) that
never move, u_0 = u_{N+1} = 0 and p_0 = p_{N+1} = 0 at every t.  The kernels see a fixed wall
as a bead of infinite mass: 1/m' = 0, so that no kick or drift ever moves it.  A moving wall
(a prescribed u_0(t)) would be a second boundary here, with the kicks reading its position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FixedWalls:
    """Two walls that never move: beads 0 and N+1 at u = 0, of infinite mass."""

    name: str = "fixed"

    def apply(self, invm: np.ndarray) -> np.ndarray:
        """The beads' 1/m' with the walls' set to 0 (in place; returned)."""
        invm[0] = invm[-1] = 0.0
        return invm


#: the boundaries by name; the chain's ends are ``fixed`` unless a scene asks otherwise
BOUNDARIES = {"fixed": FixedWalls()}
FIXED = BOUNDARIES["fixed"]
