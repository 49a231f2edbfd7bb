"""The compute-time estimate of a run: a short timed integration of realization 0
(``calibrate``), extrapolated to the ensemble with the window's growth (``granchain status``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .spec import RunSpec

#: the window front moves at about 1.4 times the long-wave sound speed (measured at the paper's
#: point: 6607 beads per step on average over t <= 1e4, alpha = 2, sound speed 0.47 site per
#: unit time)
WINDOW_SPEED_FACTOR = 1.4


@dataclass(frozen=True)
class Calibration:
    bead_steps_per_s: float
    steps: int
    beads: int
    bead_steps: float  # of the whole ensemble (window: estimated)
    seconds: float  # estimated compute time with n_jobs workers
    windowed: bool

    def line(self, n_jobs: int) -> str:
        how = ("the window following the front at ~1.4x the linear sound speed" if self.windowed
               else "the whole chain every step")
        return (f"compute: about {_fmt_time(self.seconds)} on {n_jobs} worker(s) "
                f"({self.bead_steps:.2g} bead-steps at {self.bead_steps_per_s:.3g} per second "
                f"per worker, measured on {self.steps} steps of realization 0 over "
                f"{self.beads} beads; {how})")


def _fmt_time(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


def sound_speed(spec: RunSpec) -> Optional[float]:
    """Long-wave sound speed (sites per unit normalized time) of realization 0, from the
    linearized chain: sqrt(k_eff / <m>), 1/k_eff = <1/K_n>; None for F = 0 (no linear sound)."""
    from .initial import make_chain

    if spec.model == "hertz" and not spec.chain.precompression:
        return None
    sub = spec.model_copy(deep=True)  # an intensive property: 10^5 beads tell it
    sub.chain.N = min(spec.chain.N, 100000)
    sub.excitation.site = None
    c = make_chain(sub, 0)
    k = c.K[2:-1] if c.N > 1 else c.K[1:]
    m = 1.0 / c.invm[1:-1]
    return float(math.sqrt(1.0 / np.mean(1.0 / k) / np.mean(m)))


def calibrate(spec: RunSpec, n_jobs: int = 1, min_seconds: float = 0.3,
              max_beads: int = 20000) -> Calibration:
    """Time a few hundred steps of realization 0 (over at most ``max_beads`` beads, the whole
    chain every step; with the deviation vector an observable asks for) and extrapolate to the
    ensemble."""
    from .initial import initial_state, make_chain
    from .stepper import Stepper
    from .timestep import resolve_dt

    cal = spec.model_copy(deep=True)
    cal.chain.N = min(spec.chain.N, max_beads)
    cal.excitation.site = None
    if spec.integration.dt == "auto":  # the pilots on the capped chain choose dt (ValueError)
        cal = resolve_dt(cal)[0]
        spec = spec.model_copy(deep=True)
        spec.integration.dt = cal.integration.dt
    chain = make_chain(cal, 0)
    u, p = initial_state(cal, chain)
    st = Stepper(chain, spec.integration.method, spec.integration.dt, window=False)
    from . import observe

    w = observe.initial_tangent(observe.active(cal), cal, chain, 0)
    if w is not None:  # tangent dynamics: time the steps with it
        st.follow(w)
    st.advance(u, p, 2)  # compiled already in most cases; this loads the kernels
    steps, elapsed = 0, 0.0
    n = 50
    while elapsed < min_seconds and steps < 100000:
        t0 = time.perf_counter()
        st.advance(u, p, n)
        elapsed += time.perf_counter() - t0
        steps += n
        n *= 2
    rate = steps * chain.N / max(elapsed, 1e-9)
    N = spec.chain.N
    dt = spec.integration.dt
    n_steps = spec.integration.n_steps
    c = sound_speed(spec) if spec.integration.window else None
    if c is not None:  # sum over the steps of min(N, a t + b): the window, then the chain
        a, b = 2 * WINDOW_SPEED_FACTOR * c, 200.0
        k_sat = min(n_steps, max(0, int((N - b) / (a * dt))))  # steps before it fills the chain
        per_real = b * k_sat + a * dt * k_sat * (k_sat + 1) / 2 + float(N) * (n_steps - k_sat)
    else:
        per_real = float(N) * n_steps
    total = per_real * spec.ensemble.realizations
    jobs = max(1, min(n_jobs, spec.ensemble.realizations))
    return Calibration(rate, steps, chain.N, total, total / rate / jobs, c is not None)
