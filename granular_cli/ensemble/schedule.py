"""Observation schedules: the integer steps at which a realization is observed (pure numpy,
no kernels: the resource estimate and the store read them without numba).  Time = step * dt.

A schedule holds the log-spaced ``samples`` (every realization's series) and one array of
steps per kind that an observable declares (observe/: ``schedule`` and ``schedule_steps``);
``observe.make_schedule`` builds it from a spec.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

_EMPTY = np.zeros(0, np.int64)
#: a ratio that is an integer in exact arithmetic may fall just below it in floating point
#: (3 * 0.1 / 0.1): its floor is taken with this slack
FLOOR_SLACK = 1e-9


def floor_count(x: float) -> int:
    """floor(x) of a ratio meant to be exact, e.g. the samples of a decade or the points of a
    linear grid: 2.9999999999 counts as 3."""
    return int(np.floor(x + FLOOR_SLACK))


def to_steps(times: Iterable[float], dt: float, n_steps: int) -> np.ndarray:
    """The steps nearest the given times, within 1..n_steps, unique and sorted."""
    s = np.rint(np.asarray(list(times), dtype=np.float64) / dt).astype(np.int64)
    return np.unique(np.clip(s, 1, n_steps))


def log_sample_steps(n_steps: int, points_per_decade: int) -> np.ndarray:
    """Steps log-spaced from 1 to n_steps, points_per_decade per decade, rounded, unique."""
    k = np.arange(0, floor_count(points_per_decade * np.log10(n_steps)) + 1)
    s = np.rint(10.0 ** (k / points_per_decade)).astype(np.int64)
    return np.unique(np.concatenate([s, [n_steps]]).clip(1, n_steps))


def linear_steps(interval: float, dt: float, n_steps: int) -> np.ndarray:
    """The steps of a linear time grid interval, 2 interval, ... <= n_steps dt."""
    n = floor_count(n_steps * dt / interval)
    return to_steps(interval * np.arange(1, n + 1), dt, n_steps)


@dataclass(frozen=True)
class Schedule:
    """Observation steps (integers, time = step * dt): the log-spaced ``samples`` and the steps
    of every other kind (``kinds``: kind -> steps; ``of(kind)``, or ``schedule.<kind>``)."""

    dt: float
    n_steps: int
    samples: np.ndarray  # log-spaced: m2, P, energy, ...
    kinds: dict = field(default_factory=dict)

    def of(self, kind: str) -> np.ndarray:
        return self.samples if kind == "samples" else self.kinds.get(kind, _EMPTY)

    def __getattr__(self, name):  # schedule.profiles, schedule.gaps, ...
        if name.startswith("_") or name == "kinds":
            raise AttributeError(name)
        return self.kinds.get(name, _EMPTY)

    @property
    def all_steps(self) -> np.ndarray:
        return np.unique(np.concatenate([self.samples, *self.kinds.values()]))

    def halved(self) -> "Schedule":
        """The same observation times with dt / 2 (every step index doubled; exact in binary
        floating point, so step * dt is the same number)."""
        return Schedule(dt=self.dt / 2, n_steps=2 * self.n_steps, samples=2 * self.samples,
                        kinds={k: 2 * v for k, v in self.kinds.items()})
