"""Beads, a law and a boundary into the chain the kernels take (docs/MODEL.md §2)."""

from __future__ import annotations

import numpy as np

from .beads.base import Beads
from .boundaries import FIXED, FixedWalls
from .chain import Chain, powers
from .laws import Form


def contact_arrays(a: np.ndarray, overlap: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                          np.ndarray]:
    """(A', delta', 1/delta', K') of contacts 1..N+1 from their Hertz factors a_n (index 0
    unused, 0): A' = a/6, K' = a^(2/3)/4 and, where the law's form carries the static overlap
    (``overlap``: F > 0), delta' = a^(-2/3), 1/delta' = a^(2/3); else 0."""
    n = a.size
    A = a / 6.0
    K = np.zeros(n)
    a23 = powers(a[1:], 2.0 / 3.0)
    K[1:] = a23 / 4.0
    delta = np.zeros(n)
    invdelta = np.zeros(n)
    if overlap:
        delta[1:] = powers(a[1:], -2.0 / 3.0)
        invdelta[1:] = a23
    return A, delta, invdelta, K


def assemble(beads: Beads, form: Form, boundary: FixedWalls = FIXED) -> Chain:
    """The chain of these beads run by a law's form, its ends held by ``boundary``; the law's
    extra coefficients (K3, K4) follow from K' and 1/delta' (Chain)."""
    A, delta, invdelta, K = contact_arrays(beads.a, form.overlap)
    invm = beads.invm.copy()
    boundary.hold(invm, A, delta, invdelta, K)
    return Chain(form.code, beads.radii, invm, A, delta, invdelta, K)
