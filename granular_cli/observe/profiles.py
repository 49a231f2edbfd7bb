"""Energy profiles: h_n of every bead at the times of ``observe.profiles``, every realization
(docs/MODEL.md §6; the ensemble profiles of the paper's Figs. 3 and 11)."""

from __future__ import annotations

from typing import List

from pydantic import Field

from ..ensemble.schedule import to_steps
from ..interface.sections import Section
from .base import IN_TIME, NORMALIZED_TIME, Observable, Variable, check_times


class ProfilesSpec(Section):
    """Ensemble energy profiles: h_n of every bead at the given times, every realization."""

    times: List[float] = Field(min_length=1)


class Profiles(Observable):
    """Energy profiles h_n of every bead at the times of observe.profiles."""

    name = "profiles"
    section = "profiles"
    Section = ProfilesSpec
    schedule = "profiles"
    size_key = "observe.profiles.times"

    def check(self, spec):
        check_times(self.section, spec.observe.profiles.times, spec.integration.t_max)

    def schedule_steps(self, spec, dt, n_steps):
        return to_steps(spec.observe.profiles.times, dt, n_steps)

    def variables(self, spec):
        return (Variable("energy_profile", ("realization", "profile_time", "bead"), "1",
                         "energy fraction h_n = E_n / sum E_n"),)

    def shapes(self, spec, sched):
        return {"energy_profile": (sched.profiles.size, spec.chain.N + 2)}

    def record(self, obs, out, j):
        out["energy_profile"][j] = obs.E / obs.E.sum()

    def coords(self, spec, sched, present):
        return {"profile_time": ("profile_time", sched.profiles * sched.dt,
                                 "time of the energy profiles" + IN_TIME, NORMALIZED_TIME)}

    @property
    def reducers(self):
        from ..analysis.profiles import reduce_profiles
        return (reduce_profiles,)
