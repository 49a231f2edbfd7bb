"""The radii of each realization: its disorder, R_n / R (docs/MODEL.md §1)."""

from __future__ import annotations

from .base import Observable, Variable


class Radii(Observable):
    """The radii of the realization (its disorder), R_n / R."""

    name = "radii"

    def variables(self, spec):
        return (Variable("radii", ("realization", "bead"), "1",
                         "bead radius R_n / R (R = chain.radius_m)"),)

    def shapes(self, spec, sched):
        return {"radii": (spec.chain.N + 2,)}

    def allocate(self, spec, sched, chain):
        return {"radii": chain.radii}
