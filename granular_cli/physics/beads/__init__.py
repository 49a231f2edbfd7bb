"""The kinds of chain: how realization i's beads are drawn (radii, masses, contact constants),
one module per kind, each from ``SeedSequence([seed, i])`` alone.  Today's kind, ``radii``
(radii.py): radii i.i.d. uniform in [R, alpha R], one material, each bead's mass and each
contact's constants from its radii."""

from __future__ import annotations

from . import radii
from .base import Beads

#: every kind by name
KINDS = {"radii": radii}

__all__ = ["Beads", "KINDS", "radii"]
