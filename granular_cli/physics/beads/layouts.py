"""Chains laid out from bead kinds (docs/MODEL.md §8): ``random`` (each bead's kind drawn with
the given fractions from SeedSequence([seed, i])), ``periodic`` (the kinds of ``pattern`` in
order from bead 1, repeated: a dimer is [0, 1]), ``tapered`` (R_n = R (1 - taper)^(n - 1), one
material) and ``file`` (a row per bead: radius_m [, density, modulus, Poisson ratio]).  The
walls are spheres of the chain's own material and radius R (chain.radius_m); they are fixed, so
only their contacts with beads 1 and N feel them.  ``defects`` then replace beads by kinds (an
impurity)."""

from __future__ import annotations

import numpy as np

from .materials import Table, kind_values, uniform


def _of_kinds(index: np.ndarray, values: list, chain) -> Table:
    """Beads 1..N of kinds ``index`` (into ``values``), walls of the chain's own."""
    t = uniform(index.size, chain)
    cols = [c.copy() for c in (t.radius, t.density, t.modulus, t.poisson)]
    for k, v in enumerate(values):
        sel = np.flatnonzero(index == k) + 1
        for col, x in zip(cols, v):
            col[sel] = x
    return Table(*cols)


def table(chain, seed: int, realization: int) -> Table:
    """Realization ``realization``'s table of a chain laid out from kinds (its defects
    applied)."""
    b, N = chain.beads, chain.N
    values = [kind_values(k, chain) for k in (b.kinds or ())]
    if b.kind == "random":
        rng = np.random.default_rng(np.random.SeedSequence([seed, realization]))
        cut = np.cumsum(b.fractions)
        cut[-1] = 1.0 + 1e-12  # every draw below the last edge
        t = _of_kinds(np.searchsorted(cut, rng.random(N), side="right"), values, chain)
    elif b.kind == "periodic":
        pattern = np.asarray(b.pattern)
        t = _of_kinds(pattern[np.arange(N) % pattern.size], values, chain)
    elif b.kind == "tapered":
        t = uniform(N, chain)
        t.radius[1:-1] = (1.0 - b.taper) ** np.arange(N)
    else:  # file
        from ...interface.chain_spec import read_bead_file

        t = uniform(N, chain)
        for n, row in enumerate(read_bead_file(b.path), start=1):
            own = (t.radius[n] * chain.radius_m, t.density[n], t.modulus[n], t.poisson[n])
            got = [own[j] if v is None else v for j, v in enumerate(row)]
            t.radius[n] = got[0] / chain.radius_m
            t.density[n], t.modulus[n], t.poisson[n] = got[1:]
    return with_defects(t, chain)


def with_defects(t: Table, chain) -> Table:
    b = chain.beads
    if not b.defects:
        return t
    return t.replaced([d.site for d in b.defects],
                      [kind_values(b.kinds[d.kind], chain) for d in b.defects])
