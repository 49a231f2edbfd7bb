"""Tangent dynamics (docs/CHAOS.md): a deviation vector w = (du, dp) follows the orbit through
the tangent map of every stage; at the log-spaced samples, the finite-time maximum Lyapunov
exponent and the second moment, participation number and centroid of the deviation vector
distribution xi_n, with the centroid of the energy."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ..physics.boundaries import boundary_of
from ..numerics.methods import TANGENT_METHODS
from ..interface.sections import Section
from .base import Observable, Variable

#: w(0) of observe.lyapunov when the spec does not say (docs/CHAOS.md recommends random: a
#: single-site vector needs a transient to turn into the most unstable direction)
DEFAULT_INITIAL = "random"


class LyapunovSpec(Section):
    """Tangent dynamics (docs/CHAOS.md): a deviation vector w = (du, dp) follows the orbit;
    the finite-time maximum Lyapunov exponent and the moments of the deviation vector
    distribution at the log-spaced samples."""

    initial: Literal["site", "random"] = Field(
        DEFAULT_INITIAL, description="w(0): du = 1 at n0 (site), or a unit vector of normal "
                                     "deviates over the beads within half_width of n0 (random)")
    half_width: int = Field(10, ge=0, description="random: beads n0-half_width .. n0+half_width")


def check_tangent_dynamics(spec, key: str) -> None:
    """What tangent dynamics needs of a spec (ValueError, one line naming ``key``): a method
    with a tangent map, a chain that neither a driven wall nor dashpots act on."""
    if boundary_of(spec).moves:
        raise ValueError(f"{key}: the tangent map of a driven wall is not here yet; drop {key} "
                         f"or use another excitation")
    if spec.dissipation is not None:
        raise ValueError(f"{key}: the tangent map of the dashpots is not here yet; drop {key} "
                         f"or dissipation")
    if spec.integration.method not in TANGENT_METHODS:
        raise ValueError(f"{key}: method {spec.integration.method} has no tangent map (its "
                         f"corrector's is singular where a contact closes); allowed: "
                         f"{', '.join(TANGENT_METHODS)}")


def initial_tangent(spec, chain, realization: int):
    """w(0) of observe.lyapunov, a unit vector (stepper.Tangent): ``site``, du_{n0} = 1 and
    everything else 0; ``random``, du_n and dp_n standard normal deviates for the beads within
    half_width of n0 (the second child of SeedSequence([seed, realization]), whose entropy also
    draws the radii), divided by their norm."""
    from ..numerics.stepper import Tangent

    lyap = spec.observe.lyapunov
    du, dp = np.zeros(chain.N + 2), np.zeros(chain.N + 2)
    n0 = spec.site
    if lyap.initial == "site":
        du[n0] = 1.0
    else:
        a, b = max(1, n0 - lyap.half_width), min(chain.N, n0 + lyap.half_width)
        seq = np.random.SeedSequence([spec.ensemble.seed, realization]).spawn(2)[1]
        g = np.random.default_rng(seq).standard_normal((2, b - a + 1))
        g /= np.sqrt(np.sum(g * g))
        du[a:b + 1], dp[a:b + 1] = g[0], g[1]
    return Tangent(du, dp)


class Lyapunov(Observable):
    """Lambda(t) and the DVD's moments at the log-spaced samples (the vector is renormalized
    at every sample, which changes nothing but the bookkeeping)."""

    name = "lyapunov"
    section = "lyapunov"
    Section = LyapunovSpec
    dump_when_absent = False  # added after 0.3.0: earlier specs keep their text and hash
    schedule = "samples"
    NAMES = ("lyapunov", "dvd_m2", "dvd_participation", "dvd_centroid", "energy_centroid")

    def check(self, spec):
        check_tangent_dynamics(spec, "observe.lyapunov")

    def variables(self, spec):
        d = ("realization", "time")
        return (
            Variable("lyapunov", d, "1", "finite-time maximum Lyapunov exponent "
                     "Lambda = ln(||w(t)|| / ||w(0)||) / t, ||w||^2 = sum_n (du_n^2 + dp_n^2), "
                     "in units of the normalized frequency omega_c (1/s: times 1/time_unit_s)"),
            Variable("dvd_m2", d, "1", "second moment of the deviation vector distribution, "
                     "sum_n (n - n0)^2 xi_n, in sites^2"),
            Variable("dvd_participation", d, "1", "participation number of the deviation "
                     "vector distribution, 1 / sum_n xi_n^2, in sites"),
            Variable("dvd_centroid", d, "1", "centre of the deviation vector distribution, "
                     "sum_n (n - n0) xi_n, in sites"),
            Variable("energy_centroid", d, "1",
                     "centre of the energy distribution, sum_n (n - n0) h_n, in sites"),
        )

    def shapes(self, spec, sched):
        return {n: (sched.samples.size,) for n in self.NAMES}

    def allocate(self, spec, sched, chain):
        return {n: np.full(sched.samples.size, np.nan) for n in self.NAMES}

    def record(self, obs, out, j):
        from ..numerics.measures import centroid, deviation_weights, energy_moments

        w = obs.tangent
        ln = w.renormalize()
        out["lyapunov"][j] = ln / obs.t if obs.t > 0 else np.nan
        xi = deviation_weights(w.du, w.dp)
        N = obs.chain.N
        _, out["dvd_m2"][j], out["dvd_participation"][j] = energy_moments(xi, obs.n0, 1, N)
        out["dvd_centroid"][j] = centroid(xi, obs.n0, 1, N)
        out["energy_centroid"][j] = centroid(obs.E, obs.n0, 1, N)

    def initial_tangent(self, spec, chain, realization):
        return initial_tangent(spec, chain, realization)

    def work_bytes(self, spec):
        return 3 * 8 * (spec.chain.N + 2)  # the deviation vector (du, dp) and its stiffnesses

    @property
    def reducers(self):
        from ..analysis.chaos import reduce_lyapunov
        return (reduce_lyapunov,)
