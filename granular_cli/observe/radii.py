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


class ChainBeads(Observable):
    """With chain.beads (docs/MODEL.md §8): each bead's normalized mass and each contact's
    constant A', so that the chain can be rebuilt from the file alone (the radii alone do not
    give them: masses and materials are the kind's).  Today's chain, rebuilt from its radii,
    records neither."""

    name = "chain_beads"
    in_state = False

    def active(self, spec) -> bool:
        return spec.chain.beads is not None

    def variables(self, spec):
        return (Variable("mass", ("realization", "bead"), "1",
                         "bead mass m_n / m~ (m~: a bead of the chain's own material and "
                         "radius R~; inf at a fixed wall)"),
                Variable("contact_A", ("realization", "chain_contact"), "1",
                         "Hertz constant A'_n = A_n / (6 A~) of contact n, between beads n-1 "
                         "and n (its overlap delta'_n = (6 A'_n)^(-2/3), its stiffness "
                         "K'_n = (6 A'_n)^(2/3) / 4)"))

    def shapes(self, spec, sched):
        return {"mass": (spec.chain.N + 2,), "contact_A": (spec.chain.N + 1,)}

    def allocate(self, spec, sched, chain):
        with np.errstate(divide="ignore"):
            mass = 1.0 / chain.invm
        return {"mass": mass, "contact_A": chain.A[1:].copy()}

    def coords(self, spec, sched, present):
        return {"chain_contact": ("chain_contact", np.arange(1, spec.chain.N + 2),
                                  "contact n, between beads n-1 and n", "1")}
