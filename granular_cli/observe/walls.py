"""Has energy reached a wall?  Every realization checks at its log-spaced samples: the largest
share of the energy within WALL_SITES beads of either wall, and the first sample time it passed
WALL_FRACTION (a spreading run whose energy reaches a wall is no longer an infinite chain)."""

from __future__ import annotations

import numpy as np

from .base import IN_TIME, NORMALIZED_TIME, Observable, Variable, num

#: energy within WALL_SITES beads of either wall above WALL_FRACTION of E: it reached a wall
WALL_SITES = 5
WALL_FRACTION = 1e-8


def wall_beads(N: int) -> np.ndarray:
    """The beads within WALL_SITES of either wall (each once, for a short chain)."""
    ws = min(WALL_SITES, N)
    return np.unique(np.r_[np.arange(1, ws + 1), np.arange(N - ws + 1, N + 1)])


def reached(ds) -> np.ndarray:
    """Per realization of a run Dataset: whether its energy reached a wall (a wall_time)."""
    return np.isfinite(ds["wall_time"].values)


class Walls(Observable):
    """The largest wall share and the first time it passed WALL_FRACTION."""

    name = "walls"
    schedule = "samples"

    def variables(self, spec):
        return (
            Variable("wall_energy_max", ("realization",), "1",
                     f"largest share of the energy within {WALL_SITES} beads of either wall",
                     fill=0.0),
            Variable("wall_time", ("realization",), NORMALIZED_TIME,
                     f"first sample time with more than {num(WALL_FRACTION)} of the energy within "
                     f"{WALL_SITES} beads of a wall, NaN if never" + IN_TIME),
        )

    def allocate(self, spec, sched, chain):
        return {"wall_energy_max": np.array(0.0), "wall_time": np.array(np.nan)}

    def record(self, obs, out, j):
        wall = float(obs.E[wall_beads(obs.chain.N)].sum() / obs.moments[0])
        if wall > out["wall_energy_max"]:
            out["wall_energy_max"] = np.array(wall)
        if wall > WALL_FRACTION and np.isnan(out["wall_time"]):
            out["wall_time"] = np.array(obs.t)
