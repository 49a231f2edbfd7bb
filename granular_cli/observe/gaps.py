"""Gaps: which contacts near n0 are open (delta_n + u_{n-1} - u_n < 0), on the linear time grid
of ``observe.gaps`` from t = 0, and whether (and first when) each was ever open, checked before
every kick (docs/MODEL.md §6; the paper's Fig. 7)."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from ..ensemble.schedule import linear_steps
from ..interface.sections import Section
from .base import IN_TIME, NORMALIZED_TIME, Observable, Variable, check_interval


class GapsSpec(Section):
    """Gap-open indicator of the contacts near the excited bead on a linear time grid."""

    half_width: int = Field(100, ge=1, description="contacts n0-half_width+1 .. n0+half_width")
    interval: float = Field(10.0, gt=0, description="spacing of the linear time grid")


def gap_contacts(spec) -> np.ndarray:
    """Contacts observed for gaps: n0-half_width+1 .. n0+half_width, within 1..N+1."""
    hw, n0, N = spec.observe.gaps.half_width, spec.site, spec.chain.N
    return np.arange(max(1, n0 - hw + 1), min(N + 1, n0 + hw) + 1)


class Gaps(Observable):
    """Open contacts near n0 on a linear grid, and the first opening of each (every kick)."""

    name = "gaps"
    section = "gaps"
    Section = GapsSpec
    schedule = "gaps"
    size_key = "observe.gaps.half_width"

    def check(self, spec):
        it = spec.integration
        check_interval(self.section, spec.observe.gaps.interval, it.dt, it.t_max)

    def schedule_steps(self, spec, dt, n_steps):
        return np.r_[0, linear_steps(spec.observe.gaps.interval, dt, n_steps)]  # from t = 0

    def variables(self, spec):
        d = ("realization", "contact")
        return (Variable("gap_open", ("realization", "gap_time", "contact"), "1",
                         "1 where contact n is open: delta_n + u_{n-1} - u_n < 0", np.uint8),
                Variable("gap_ever_open", d, "1",
                         "1 where contact n was open at some kick of the run (checked before "
                         "every kick, at the u it uses)", np.uint8),
                Variable("gap_first_open_time", d, NORMALIZED_TIME,
                         "start of the step in whose kicks contact n was first seen open "
                         "(within one dt), NaN if never" + IN_TIME))

    def shapes(self, spec, sched):
        nc = gap_contacts(spec).size
        return {"gap_open": (sched.gaps.size, nc), "gap_ever_open": (nc,),
                "gap_first_open_time": (nc,)}

    def allocate(self, spec, sched, chain):
        out = super().allocate(spec, sched, chain)
        out["gap_first_open_time"][:] = np.nan
        return out

    def record(self, obs, out, j):
        from ..numerics.measures import gap_open
        out["gap_open"][j] = gap_open(obs.chain, obs.u, gap_contacts(obs.spec))

    def watch(self, spec):
        return gap_contacts(spec)

    def watched(self, out, first_open, dt):
        seen = first_open >= 0
        out["gap_ever_open"] = seen.astype(np.uint8)
        out["gap_first_open_time"] = np.where(seen, first_open * dt, np.nan)

    def unwatched(self, out, dt):
        t = np.asarray(out["gap_first_open_time"], np.float64)
        return np.where(np.isnan(t), -1, np.rint(np.nan_to_num(t, nan=0.0) / dt)).astype(np.int64)

    def coords(self, spec, sched, present):
        return {"gap_time": ("gap_time", sched.gaps * sched.dt,
                             "time of the gap observations" + IN_TIME, NORMALIZED_TIME),
                "contact": ("contact", gap_contacts(spec),
                            "contact n, between beads n-1 and n", "1")}

    @property
    def reducers(self):
        from ..analysis.gaps import reduce_gaps
        return (reduce_gaps,)
