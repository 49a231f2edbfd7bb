"""The kinds of chain: how realization i's beads are drawn (radii, masses, contact constants),
each from ``SeedSequence([seed, i])`` alone (docs/MODEL.md §8).  Today's kind, ``radii``
(radii.py): radii i.i.d. uniform in [R, alpha R], one material, each bead's mass and each
contact's constants from its radii; ``masses`` and ``contacts`` (spread.py) split that disorder
in two; ``random``, ``periodic``, ``tapered`` and ``file`` (layouts.py) lay chains out from
bead kinds of their own sizes and materials (materials.py: Hertz's law for two materials)."""

from __future__ import annotations

from . import layouts, radii, spread
from .base import Beads
from .materials import Table, beads_of

#: the kinds drawn as today's radii, by name: (N, alpha, seed, realization) -> Beads
SPREAD = {"radii": radii.draw, "masses": spread.masses, "contacts": spread.contacts}
#: today's kind by name (excitation.overlap turns its radii)
KINDS = {"radii": radii}


def draw(chain, seed: int, realization: int) -> Beads:
    """Realization ``realization``'s beads of a chain spec (spec.ChainSpec): today's radii
    where ``chain.beads`` is absent (the same numbers), else its kind's."""
    b = chain.beads
    if b is None or (b.kind in SPREAD and not b.defects):
        kind = "radii" if b is None else b.kind
        return SPREAD[kind](chain.N, chain.spread, seed, realization)
    if b.kind == "radii":  # drawn, then beads replaced: through the materials
        drawn = radii.draw_radii(chain.N, chain.spread, seed, realization)
        return beads_of(layouts.with_defects(Table(drawn, *_own(chain, drawn.size)), chain),
                        chain)
    return beads_of(layouts.table(chain, seed, realization), chain)


def _own(chain, n: int):
    import numpy as np

    full = np.ones(n)
    return (chain.density_kg_m3 * full, chain.youngs_modulus_Pa * full,
            chain.poisson_ratio * full)


__all__ = ["Beads", "KINDS", "SPREAD", "Table", "beads_of", "draw", "radii"]
