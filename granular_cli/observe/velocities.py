"""Velocity snapshots du_n/dt of every bead at the times of ``observe.velocities``, for the
realizations it names (the fronts of the paper's Fig. 8)."""

from __future__ import annotations

from typing import List

import numpy as np
from pydantic import Field

from ..ensemble.schedule import to_steps
from ..interface.sections import Section
from .base import (IN_TIME, IN_VELOCITY, NORMALIZED_TIME, NORMALIZED_VELOCITY, Observable,
                   Variable, check_realizations, check_times)


class VelocitiesSpec(Section):
    """Velocity snapshots du_n/dt of every bead at given times for chosen realizations."""

    times: List[float] = Field(min_length=1)
    realizations: List[int] = Field([0], min_length=1)


class Velocities(Observable):
    """du_n/dt of every bead at the given times."""

    name = "velocities"
    section = "velocities"
    Section = VelocitiesSpec
    schedule = "velocities"
    size_key = "observe.velocities.times"

    def check(self, spec):
        sec = spec.observe.velocities
        check_times(self.section, sec.times, spec.integration.t_max)
        check_realizations(self.section, sec.realizations, spec.ensemble.realizations)

    def schedule_steps(self, spec, dt, n_steps):
        return to_steps(spec.observe.velocities.times, dt, n_steps)

    def variables(self, spec):
        return (Variable("velocity", ("velocity_realization", "velocity_time", "bead"),
                         NORMALIZED_VELOCITY, "bead velocity du_n/dt" + IN_VELOCITY),)

    def shapes(self, spec, sched):
        return {"velocity": (sched.velocities.size, spec.chain.N + 2)}

    def record(self, obs, out, j):
        from ..numerics.measures import velocities
        out["velocity"][j] = velocities(obs.chain, obs.p)

    def coords(self, spec, sched, present):
        return {"velocity_realization": ("velocity_realization", np.array(present, np.int64),
                                         "realization of the velocity snapshots", "1"),
                "velocity_time": ("velocity_time", sched.velocities * sched.dt,
                                  "time of the velocity snapshots" + IN_TIME, NORMALIZED_TIME)}

    @property
    def reducers(self):
        from ..analysis.fronts import reduce_velocities
        return (reduce_velocities,)
