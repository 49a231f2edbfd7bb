"""The deviation vector distribution xi_n of every bead at the times of ``observe.dvd``, with
the leading edges of the energy distribution at the same times (docs/CHAOS.md; needs
``observe.lyapunov``, whose deviation vector it distributes)."""

from __future__ import annotations

from typing import List

import numpy as np
from pydantic import Field

from ..ensemble.schedule import to_steps
from ..interface.sections import Section
from .base import IN_TIME, NORMALIZED_TIME, Observable, Variable, check_times, num

#: the energy's front drawn over a DVD: the outermost beads with E_n >= this * max_n E_n
#: (E ~ velocity^2: the leading edge of analysis FRONT_THRESHOLD = 1e-6 on |du/dt|)
ENERGY_FRONT_FRACTION = 1e-12


class DvdSpec(Section):
    """Deviation vector distribution xi_n of every bead at the given times, every realization
    (needs observe.lyapunov)."""

    times: List[float] = Field(min_length=1)


class DeviationDistribution(Observable):
    """xi_n = (du_n^2 + dp_n^2) / ||w||^2 and the energy's leading edges."""

    name = "dvd"
    section = "dvd"
    Section = DvdSpec
    dump_when_absent = False  # added after 0.3.0: earlier specs keep their text and hash
    schedule = "dvd"
    size_key = "observe.dvd.times"

    def check(self, spec):
        if spec.observe.lyapunov is None:
            raise ValueError("observe.dvd needs observe.lyapunov (the deviation vector it "
                             "distributes), e.g. lyapunov: {initial: random}")
        check_times(self.section, spec.observe.dvd.times, spec.integration.t_max)

    def schedule_steps(self, spec, dt, n_steps):
        return to_steps(spec.observe.dvd.times, dt, n_steps)

    def variables(self, spec):
        return (Variable("dvd", ("realization", "dvd_time", "bead"), "1",
                         "deviation vector distribution xi_n = (du_n^2 + dp_n^2) / ||w||^2"),
                Variable("dvd_energy_front", ("realization", "dvd_time", "side"), "1",
                         "n - n0 of the outermost beads left and right with E_n >= "
                         f"{num(ENERGY_FRONT_FRACTION)} max_n E_n (the energy's leading "
                         "edges), in sites", np.int64))

    def shapes(self, spec, sched):
        return {"dvd": (sched.dvd.size, spec.chain.N + 2),
                "dvd_energy_front": (sched.dvd.size, 2)}

    def record(self, obs, out, j):
        from ..numerics.measures import deviation_weights, front_edges

        xi = deviation_weights(obs.tangent.du, obs.tangent.dp)
        out["dvd"][j] = xi / xi.sum()
        out["dvd_energy_front"][j] = front_edges(obs.E, obs.n0, ENERGY_FRONT_FRACTION)

    def coords(self, spec, sched, present):
        return {"dvd_time": ("dvd_time", sched.dvd * sched.dt,
                             "time of the deviation vector distributions" + IN_TIME,
                             NORMALIZED_TIME),
                "side": ("side", np.array([-1, 1], np.int64), "-1: left of n0, 1: right", "1")}

    @property
    def reducers(self):
        from ..analysis.chaos import reduce_dvd
        return (reduce_dvd,)
