"""What holds the chain at its ends: beads 0 and N+1 (docs/MODEL.md §1).

Today's boundary is two fixed walls: beads 0 and N+1 are spheres of their own radii (drawn
with the chain, so their contacts with beads 1 and N are Hertz contacts of two radii) that
never move, u_0 = u_{N+1} = 0 and p_0 = p_{N+1} = 0 at every t.  The kernels see a fixed wall
as a bead of infinite mass: 1/m' = 0, so that no kick or drift ever moves it.  A boundary
holds the chain's ends by what it does to the arrays of beads 0 and N+1 and of contacts 1 and
N+1 (``hold``); docs/DESIGN.md shows a second one (pistons: free ends pushed by the static
force).  A moving wall (a prescribed u_0(t)) would be one more here, with the kicks reading
its position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FixedWalls:
    """Two walls that never move: beads 0 and N+1 at u = 0, of infinite mass."""

    name: str = "fixed"

    def hold(self, invm: np.ndarray, A: np.ndarray, delta: np.ndarray, invdelta: np.ndarray,
             K: np.ndarray) -> None:
        """Hold the ends, in place: the walls' 1/m' set to 0; the wall contacts as drawn."""
        invm[0] = invm[-1] = 0.0


#: the boundaries by name; the chain's ends are ``fixed`` unless a scene asks otherwise
BOUNDARIES = {"fixed": FixedWalls()}
FIXED = BOUNDARIES["fixed"]
