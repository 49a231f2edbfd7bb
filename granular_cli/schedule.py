"""Observation schedules: the integer steps at which a realization is observed (pure numpy,
no kernels: the resource estimate and the store read them without numba).  Time = step * dt.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from .spec import RunSpec


def _to_steps(times: Iterable[float], dt: float, n_steps: int) -> np.ndarray:
    s = np.rint(np.asarray(list(times), dtype=np.float64) / dt).astype(np.int64)
    return np.unique(np.clip(s, 1, n_steps))


@dataclass(frozen=True)
class Schedule:
    """Observation steps (integers, time = step * dt) of each kind of observation.  Step 0
    (t = 0, before the first step) only in ``gaps``."""

    dt: float
    n_steps: int
    samples: np.ndarray  # log-spaced: m2, P, energy, ...
    profiles: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    gaps: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    spacetime: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    velocities: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    dvd: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    @property
    def all_steps(self) -> np.ndarray:
        return np.unique(np.concatenate([self.samples, self.profiles, self.gaps,
                                         self.spacetime, self.velocities, self.dvd]))

    def halved(self) -> "Schedule":
        """The same observation times with dt / 2 (every step index doubled; exact in binary
        floating point, so step * dt is the same number)."""
        return Schedule(dt=self.dt / 2, n_steps=2 * self.n_steps, samples=2 * self.samples,
                        profiles=2 * self.profiles, gaps=2 * self.gaps,
                        spacetime=2 * self.spacetime, velocities=2 * self.velocities,
                        dvd=2 * self.dvd)


def log_sample_steps(n_steps: int, points_per_decade: int) -> np.ndarray:
    """Steps log-spaced from 1 to n_steps, points_per_decade per decade, rounded, unique."""
    k = np.arange(0, int(np.floor(points_per_decade * np.log10(n_steps) + 1e-9)) + 1)
    s = np.rint(10.0 ** (k / points_per_decade)).astype(np.int64)
    return np.unique(np.concatenate([s, [n_steps]]).clip(1, n_steps))


def _linear_steps(interval: float, dt: float, n_steps: int) -> np.ndarray:
    n = int(np.floor(n_steps * dt / interval + 1e-9))
    return _to_steps(interval * np.arange(1, n + 1), dt, n_steps)


def make_schedule(spec: RunSpec) -> Schedule:
    dt, n = spec.integration.dt, spec.integration.n_steps
    o = spec.observe
    empty = np.zeros(0, np.int64)
    return Schedule(
        dt=dt,
        n_steps=n,
        samples=log_sample_steps(n, spec.output.points_per_decade),
        profiles=_to_steps(o.profiles.times, dt, n) if o.profiles else empty,
        gaps=np.r_[0, _linear_steps(o.gaps.interval, dt, n)] if o.gaps else empty,  # from t = 0
        spacetime=_linear_steps(o.spacetime.interval, dt, n) if o.spacetime else empty,
        velocities=_to_steps(o.velocities.times, dt, n) if o.velocities else empty,
        dvd=_to_steps(o.dvd.times, dt, n) if o.dvd else empty,
    )


def gap_contacts(spec: RunSpec) -> np.ndarray:
    """Contacts observed for gaps: n0-half_width+1 .. n0+half_width, within 1..N+1."""
    hw, n0, N = spec.observe.gaps.half_width, spec.site, spec.chain.N
    return np.arange(max(1, n0 - hw + 1), min(N + 1, n0 + hw) + 1)


def spacetime_beads(spec: RunSpec) -> np.ndarray:
    hw, n0, N = spec.observe.spacetime.half_width, spec.site, spec.chain.N
    return np.arange(max(1, n0 - hw), min(N, n0 + hw) + 1)
