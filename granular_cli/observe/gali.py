"""Alignment indices (docs/CHAOS.md, "GALI and SALI"): k deviation vectors follow the orbit
through the tangent map of every stage, kept orthonormal by repeated QR with the factors
accumulated (tangents.TangentSet); at the log-spaced samples, GALI_m of the first m vectors for
each order m asked, SALI of the first two, and the first k Lyapunov exponents."""

from __future__ import annotations

from typing import List, Literal

import numpy as np
from pydantic import Field

from ..interface.sections import Section
from .base import Observable, Variable
from .lyapunov import check_tangent_dynamics

#: w_j(0) of observe.gali when the spec does not say (as for observe.lyapunov: random vectors
#: need no transient to leave the directions of single beads)
DEFAULT_INITIAL = "random"
#: the orders of observe.gali when the spec does not say: GALI_2 (two vectors, with SALI) and
#: GALI_3
DEFAULT_ORDERS = (2, 3)


class GaliSpec(Section):
    """k = max(orders) deviation vectors follow the orbit; GALI_m for each order m, SALI and
    the first k Lyapunov exponents at the log-spaced samples."""

    orders: List[int] = Field(list(DEFAULT_ORDERS), min_length=1,
                              description="the orders m of GALI_m, distinct integers >= 2; "
                                          "k = max(orders) vectors are followed")
    initial: Literal["sites", "random"] = Field(
        DEFAULT_INITIAL, description="w_j(0): du = 1 at bead n0 + j - 1 (sites), or k "
                                     "orthonormalized vectors of normal deviates over the "
                                     "beads within half_width of n0 (random)")
    half_width: int = Field(10, ge=0, description="random: beads n0-half_width .. n0+half_width")


def initial_vectors(spec, chain, realization: int):
    """W(0) of observe.gali, k orthonormal vectors (tangents.TangentSet): ``sites``, w_j has
    du = 1 at bead n0 + j - 1; ``random``, du_n and dp_n standard normal deviates for the beads
    within half_width of n0 (the third child of SeedSequence([seed, realization]): not the
    radii's, not observe.lyapunov's), orthonormalized by Gram-Schmidt in order."""
    from ..numerics.tangents import TangentSet

    gali = spec.observe.gali
    k = max(gali.orders)
    du, dp = np.zeros((k, chain.N + 2)), np.zeros((k, chain.N + 2))
    n0 = spec.site
    if gali.initial == "sites":
        for j in range(k):
            du[j, n0 + j] = 1.0
        return TangentSet(du, dp)
    a, b = max(1, n0 - gali.half_width), min(chain.N, n0 + gali.half_width)
    seq = np.random.SeedSequence([spec.ensemble.seed, realization]).spawn(3)[2]
    g = np.random.default_rng(seq).standard_normal((k, 2, b - a + 1))
    du[:, a:b + 1], dp[:, a:b + 1] = g[:, 0], g[:, 1]
    return TangentSet(du, dp, orthonormal=True)


class Gali(Observable):
    """GALI_m, SALI and the first k Lyapunov exponents at the log-spaced samples (the vectors
    are orthonormalized at every sample and at least every TangentSet.check_time, which
    changes nothing but the bookkeeping)."""

    name = "gali"
    section = "gali"
    Section = GaliSpec
    dump_when_absent = False  # added after 0.5.0: earlier specs keep their text and hash
    schedule = "samples"
    NAMES = ("gali", "sali", "lyapunov_spectrum")

    def check(self, spec):
        check_tangent_dynamics(spec, "observe.gali")
        orders = spec.observe.gali.orders
        if any(m < 2 for m in orders) or len(set(orders)) != len(orders):
            raise ValueError(f"observe.gali.orders must be distinct integers >= 2 (GALI_m of "
                             f"m vectors), got {orders}")
        k, N, gali = max(orders), spec.chain.N, spec.observe.gali
        if k > 2 * N:
            raise ValueError(f"observe.gali.orders: {k} vectors in a phase space of dimension "
                             f"2N = {2 * N}; allowed: orders up to {2 * N}")
        n0 = spec.site
        if gali.initial == "sites" and n0 + k - 1 > N:
            room = (f"orders up to {N - n0 + 1}, or " if N - n0 + 1 >= 2 else "")
            raise ValueError(f"observe.gali.initial: sites puts w_{k} on bead n0 + {k - 1} = "
                             f"{n0 + k - 1}, past bead N = {N}; allowed: {room}initial: random")
        if gali.initial == "random":
            def beads(hw):
                return min(N, n0 + hw) - max(1, n0 - hw) + 1
            if k > 2 * beads(gali.half_width):
                hw = next(h for h in range(gali.half_width, N + 1) if k <= 2 * beads(h))
                raise ValueError(f"observe.gali.half_width: {k} random vectors over "
                                 f"{beads(gali.half_width)} beads span at most "
                                 f"{2 * beads(gali.half_width)} directions; allowed: half_width "
                                 f">= {hw} or orders up to {2 * beads(gali.half_width)}")

    def variables(self, spec):
        return (
            Variable("gali", ("realization", "time", "gali_order"), "1",
                     "generalized alignment index GALI_m: the volume spanned by the first m "
                     "deviation vectors, each of unit norm (the product of the singular "
                     "values of their matrix); 1 for orthonormal vectors, towards 0 as they "
                     "align (chaos: exp(-sum_{i<=m} (sigma_1 - sigma_i) t))"),
            Variable("sali", ("realization", "time"), "1",
                     "smaller alignment index min(||w1 + w2||, ||w1 - w2||) of the first two "
                     "unit deviation vectors (sqrt 2 for orthogonal ones)"),
            Variable("lyapunov_spectrum", ("realization", "time", "index"), "1",
                     "the first k finite-time Lyapunov exponents sigma_i(t) = (sum of ln R_ii "
                     "over the QR of the vectors) / t, largest first, in units of the "
                     "normalized frequency omega_c (1/s: times 1/time_unit_s)"),
        )

    def shapes(self, spec, sched):
        g = spec.observe.gali
        n = sched.samples.size
        return {"gali": (n, len(g.orders)), "sali": (n,), "lyapunov_spectrum": (n, max(g.orders))}

    def allocate(self, spec, sched, chain):
        return {k: np.full(s, np.nan) for k, s in self.shapes(spec, sched).items()}

    def record(self, obs, out, j):
        import math

        ts = obs.tangents["gali"]
        ts.orthonormalize()
        for i, m in enumerate(obs.spec.observe.gali.orders):
            out["gali"][j, i] = math.exp(ts.log_gali(m))  # 0.0 below the smallest double
        out["sali"][j] = ts.sali()
        out["lyapunov_spectrum"][j] = ts.lyapunov_spectrum(obs.t) if obs.t > 0 else np.nan

    def initial_tangent(self, spec, chain, realization):
        return initial_vectors(spec, chain, realization)

    def coords(self, spec, sched, present):
        g = spec.observe.gali
        return {"gali_order": ("gali_order", np.array(g.orders, np.int64),
                               "order m of GALI_m (the first m deviation vectors)", "1"),
                "index": ("index", np.arange(1, max(g.orders) + 1, dtype=np.int64),
                          "i of the Lyapunov exponent sigma_i, largest first", "1")}

    def work_bytes(self, spec):
        k = max(spec.observe.gali.orders)
        return 2 * 8 * k * (spec.chain.N + 2) + 8 * (spec.chain.N + 2)  # (du, dp) per vector

    @property
    def reducers(self):
        from ..analysis.gali import reduce_gali
        return (reduce_gali,)
