"""Chain realizations: radii -> normalized masses, contact coefficients A, overlaps delta, K.

The chain's parts live in physics/ (docs/DESIGN.md, "Physics"): the arrays and units in
physics/chain.py, the laws and their model codes in physics/laws/, today's kind of chain in
physics/beads/radii.py, the walls in physics/boundaries.py.  This module keeps the names that
code and scripts import from ``granular_cli.chain``, and the chain of a law by its code.
"""

from __future__ import annotations

import numpy as np

from . import laws
from .assemble import assemble
from .beads.radii import draw_radii, from_radii
from .chain import (Chain, ChainArrays, Units, chain_hash, fput_coefficients, powers,
                    units)
from .laws import fput3, fput4, harmonic, hertz

#: model codes shared with the numba kernels (each a law's: physics/laws/)
HERTZ = hertz.CODE  # Hertz contacts with precompression F > 0 (exact-rest form, docs/MODEL.md §3)
HERTZ_F0 = hertz.CODE_SONIC  # Hertz contacts without precompression: the sonic vacuum, delta = 0
HARMONIC = harmonic.CODE  # linearized chain, Eq. 5
FPUT3 = fput3.CODE  # the Hertz force expanded about the precompression to x^2 (MODEL.md §7)
FPUT4 = fput4.CODE  # ... and to x^3 (K4 < 0: unbounded below)


def model_code(model: str, precompression: bool) -> int:
    """The model code that runs the law ``model`` with or without precompression (ValueError,
    one line, where the law needs it)."""
    return laws.law(model).code(precompression)


def build_chain(radii: np.ndarray, alpha: float, model: int) -> Chain:
    """Normalized chain arrays from radii in units of R (docs/MODEL.md §2), run by the law of
    model code ``model``, between fixed walls."""
    law, precompression = laws.form_of(model)
    return assemble(from_radii(radii, alpha), law.form_for(precompression))


__all__ = ["Chain", "ChainArrays", "FPUT3", "FPUT4", "HARMONIC", "HERTZ", "HERTZ_F0", "Units",
           "build_chain", "chain_hash", "draw_radii", "fput_coefficients", "model_code",
           "powers", "units"]
