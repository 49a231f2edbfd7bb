"""What a realization starts from: its chain (the radii drawn from its own seed) and its
initial state (the excitation of spec.excitation at bead n0).  No I/O, no kernels."""

from __future__ import annotations

import numpy as np

from .chain import Chain, build_chain, draw_radii, model_code
from .spec import RunSpec


def make_chain(spec: RunSpec, realization: int) -> Chain:
    """Realization ``realization`` of the spec's chain: radii from SeedSequence([seed, i])."""
    c = spec.chain
    radii = draw_radii(c.N, c.alpha, spec.ensemble.seed, realization)
    return build_chain(radii, c.alpha, model_code(spec.model, c.precompression))


def initial_state(spec: RunSpec, chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Displacement: u_{n0} = u; momentum: du_{n0}/dt = u-dot (p = m du/dt).  All else 0."""
    u = np.zeros(chain.N + 2)
    p = np.zeros(chain.N + 2)
    n0, a = spec.site, spec.excitation.amplitude
    if spec.excitation.kind == "displacement":
        u[n0] = a
    else:
        p[n0] = a / chain.invm[n0]
    return u, p
