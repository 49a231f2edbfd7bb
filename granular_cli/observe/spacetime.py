"""A space-time map of the bead energies E_n around n0 on a linear time grid, for the
realizations of ``observe.spacetime`` (the paper's Fig. 3)."""

from __future__ import annotations

from typing import List

import numpy as np
from pydantic import Field

from ..ensemble.schedule import linear_steps
from ..interface.sections import Section
from .base import (IN_ENERGY, IN_TIME, NORMALIZED_ENERGY, NORMALIZED_TIME, Observable, Variable,
                   check_interval, check_realizations)


class SpacetimeSpec(Section):
    """Space-time map of E_n (window around n0, linear time grid) for chosen realizations."""

    half_width: int = Field(500, ge=0, description="beads n0-half_width .. n0+half_width")
    interval: float = Field(10.0, gt=0, description="spacing of the linear time grid")
    realizations: List[int] = Field([0], min_length=1)


def spacetime_beads(spec) -> np.ndarray:
    """Beads of the map: n0-half_width .. n0+half_width, within 1..N."""
    hw, n0, N = spec.observe.spacetime.half_width, spec.site, spec.chain.N
    return np.arange(max(1, n0 - hw), min(N, n0 + hw) + 1)


class Spacetime(Observable):
    """E_n of the beads around n0 at the times of a linear grid."""

    name = "spacetime"
    section = "spacetime"
    Section = SpacetimeSpec
    schedule = "spacetime"
    size_key = "observe.spacetime.half_width"

    def check(self, spec):
        sec, it = spec.observe.spacetime, spec.integration
        check_interval(self.section, sec.interval, it.dt, it.t_max)
        check_realizations(self.section, sec.realizations, spec.ensemble.realizations)

    def schedule_steps(self, spec, dt, n_steps):
        return linear_steps(spec.observe.spacetime.interval, dt, n_steps)

    def variables(self, spec):
        return (Variable("spacetime_energy", ("map_realization", "map_time", "map_bead"),
                         NORMALIZED_ENERGY, "bead energy E_n" + IN_ENERGY),)

    def shapes(self, spec, sched):
        return {"spacetime_energy": (sched.spacetime.size, spacetime_beads(spec).size)}

    def record(self, obs, out, j):
        out["spacetime_energy"][j] = obs.E[spacetime_beads(obs.spec)]

    def coords(self, spec, sched, present):
        return {"map_realization": ("map_realization", np.array(present, np.int64),
                                    "realization of the space-time map", "1"),
                "map_time": ("map_time", sched.spacetime * sched.dt,
                             "time of the space-time map" + IN_TIME, NORMALIZED_TIME),
                "map_bead": ("map_bead", spacetime_beads(spec),
                             "bead index n of the space-time map", "1")}

    @property
    def reducers(self):
        from ..analysis.profiles import reduce_spacetime
        return (reduce_spacetime,)
