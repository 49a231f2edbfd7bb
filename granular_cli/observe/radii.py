"""The chain of each realization: its radii R_n / R (its disorder, docs/MODEL.md §1) and its
hash (physics/chain.py: Chain.hash), by which paired comparisons, merges and grown runs tell
whether two files ran the same beads."""

from __future__ import annotations

import numpy as np

from .base import Observable, Variable

#: the variable of the chain's hash (merges and grown runs check it) and the hash of a part that
#: holds none (a file written before chain_hash was recorded)
CHAIN_HASH = "chain_hash"
RADII = "radii"
NO_HASH = 0


class Radii(Observable):
    """The radii of the realization (its disorder), R_n / R, and the hash of its chain."""

    name = "radii"
    in_state = False  # the chain's: allocated again when a state is restored

    def variables(self, spec):
        return (Variable("radii", ("realization", "bead"), "1",
                         "bead radius R_n / R (R = chain.radius_m)"),
                Variable(CHAIN_HASH, ("realization",), "1",
                         "the chain's identity: the first 8 bytes of the sha256 of its radii, "
                         "1/m' and Hertz constants A' (float64), a signed integer; equal in "
                         "two files of the same beads, whatever the contact law",
                         dtype=np.int64, fill=NO_HASH))

    def shapes(self, spec, sched):
        return {"radii": (spec.chain.N + 2,), CHAIN_HASH: ()}

    def allocate(self, spec, sched, chain):
        return {"radii": chain.radii, CHAIN_HASH: np.array(chain.hash, dtype=np.int64)}
