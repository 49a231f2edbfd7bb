"""The compute-time estimate of a run (``granchain status``): a short timed integration of
realization 0 and one call of each of its observables (``calibrate``), extrapolated to the wall
time of ``granchain run``: start-up, kernels, workers, steps, observers and the assembly of the
run file, with the window's growth.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from .forecast import WINDOW_SPEED_FACTOR, sound_speed
from .resources import MiB, estimate
from ..interface.spec import RunSpec


#: the run file's assembly (reading the parts, building the Dataset, compressing and writing
#: it): a fixed part and a rate over the parts' bytes, measured on the runs of
#: docs/PERFORMANCE.md ("Compute estimate"); the import of xarray and netCDF4 is timed apart
ASSEMBLY_BASE_S = 2.5
ASSEMBLY_BYTES_PER_S = 40 * MiB


def effective_workers(n_jobs: int) -> float:
    """How many of ``n_jobs`` local workers run at full speed at once: at most the cores not
    busy with other work (cores - (1-minute load average - 1, this process)), at least 1.  On
    a shared machine two workers can go no faster than one (measured: docs/PERFORMANCE.md)."""
    cores = os.cpu_count() or 1
    try:
        busy = max(0.0, os.getloadavg()[0] - 1.0)
    except (OSError, AttributeError):
        busy = 0.0
    return max(1.0, min(float(n_jobs), cores - busy))


@dataclass(frozen=True)
class Calibration:
    bead_steps_per_s: float
    steps: int
    beads: int
    bead_steps: float  # of the whole ensemble (window: estimated)
    seconds: float  # estimated wall time of granchain run with n_jobs workers, all included
    #               (the workers as fast as effective_workers says)
    windowed: bool
    startup_s: float = 0.0  # interpreter and imports (numba, kernels, xarray) of the main process
    kernels_s: float = 0.0  # loading (or, cold, compiling) the kernels in one process
    compiled: bool = False  # the cache was cold: this calibration compiled the kernels
    workers_s: float = 0.0  # starting the local workers (0 for one job)
    steps_s: float = 0.0  # the integration steps, with n_jobs workers
    observers_s: float = 0.0  # energy checks and observables at their steps, with n_jobs
    assembly_s: float = 0.0  # building and writing the run file

    def line(self, n_jobs: int) -> str:
        how = ("the window following the front at ~1.4x the linear sound speed" if self.windowed
               else "the whole chain every step")
        kern = (f"compiling the kernels {_fmt_time(self.kernels_s)} (done now: the run loads "
                f"them from the cache)" if self.compiled else
                f"loading the kernels {_fmt_time(self.kernels_s)}")
        return (f"compute: about {_fmt_time(self.seconds)} on {n_jobs} worker(s): start-up "
                f"{_fmt_time(self.startup_s)}, {kern}, workers {_fmt_time(self.workers_s)}, "
                f"steps {_fmt_time(self.steps_s)}, observers {_fmt_time(self.observers_s)}, "
                f"run file {_fmt_time(self.assembly_s)} "
                f"({self.bead_steps:.2g} bead-steps at {self.bead_steps_per_s:.3g} per second "
                f"per worker, measured on {self.steps} steps of realization 0 over "
                f"{self.beads} beads; {how})")


def _process_age() -> float:
    """Seconds since this process started (interpreter and imports so far); 0 if unknown."""
    try:
        with open("/proc/self/stat") as f:
            started = int(f.read().rsplit(")", 1)[1].split()[19])  # field 22, clock ticks
        with open("/proc/uptime") as f:
            up = float(f.read().split()[0])
        return max(0.0, up - started / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError, AttributeError):
        return 0.0


def _timed_import(*modules) -> float:
    import importlib
    import sys

    t0 = time.perf_counter()
    for m in modules:
        if m not in sys.modules:
            importlib.import_module(m)
    return time.perf_counter() - t0


def _observer_seconds(cal: RunSpec, spec: RunSpec, chain, u, p,
                      tangents: dict) -> tuple[float, float]:
    """(first-call seconds, seconds per realization of ``spec``) of the energy checks and the
    observables of realization 0, timed once each on the calibration chain and scaled to N."""
    from .. import observe
    from ..numerics.measures import total_energy
    from ..observe.status import BLOWUP_CHECK_STEPS

    sched = observe.make_schedule(cal)
    t0 = time.perf_counter()
    E0 = total_energy(chain, u, p)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    total_energy(chain, u, p)
    t_h = time.perf_counter() - t0
    E = np.zeros(chain.N + 2)
    visits, per_row = set(), 0.0
    for r in (r for r in observe.ROWS if r.wanted(cal, 0)):
        steps = r.steps(sched)
        if len(steps) == 0:
            continue
        visits.update(int(x) for x in steps)
        out = r.allocate(cal, sched, chain)
        best = np.inf
        for k in range(3):  # the first call loads the row's kernels
            obs = observe.Observation(cal, chain, u, p, E0, 0.0, 1.0, E, tangents=tangents)
            t0 = time.perf_counter()
            r.record(obs, out, 0)  # every row records from the calibration chain's state
            dt = time.perf_counter() - t0
            if k == 0:
                first += dt
            else:
                best = min(best, dt)
        per_row += len(steps) * best
    t0 = time.perf_counter()
    observe.Observation(cal, chain, u, p, E0, 0.0, 1.0, E).moments
    t_obs = time.perf_counter() - t0
    checks = spec.integration.n_steps // BLOWUP_CHECK_STEPS
    scale = spec.chain.N / chain.N
    return first, scale * ((len(visits) + checks) * t_h + len(visits) * t_obs + per_row)


def _screening_seconds(spec: RunSpec) -> float:
    """The dt check of granchain run before any work (api.check_time_step): the stability
    module and the Gershgorin bound of the first STABILITY_CHECK_REALIZATIONS chains, timed on
    realization 0."""
    if spec.integration.dt == "auto":
        return 0.0
    from ..physics.initial import initial_state, make_chain
    from .timestep import STABILITY_CHECK_REALIZATIONS

    t = _timed_import("granular_cli.numerics.stability")
    from ..numerics.stability import gershgorin_omega

    t0 = time.perf_counter()
    chain = make_chain(spec, 0)
    gershgorin_omega(chain, initial_state(spec, chain)[0])
    n = min(spec.ensemble.realizations, STABILITY_CHECK_REALIZATIONS)
    return t + n * (time.perf_counter() - t0)


@dataclass(frozen=True)
class Timings:
    """What a calibration measured on this machine (seconds, bead-steps per second), from which
    ``predict`` extrapolates: the process's age and its imports (granchain's kernels and
    stepper, xarray and netCDF4, joblib), the kernels' first load (or compilation: ``cold``),
    the steps (``rate`` over ``steps`` steps of ``beads`` beads), the observers' first calls
    and their seconds per realization, the screening before a run."""

    age_s: float
    import_s: float
    xarray_s: float
    joblib_s: float
    screening_s: float
    kernels_s: float
    cold: bool
    rate: float
    steps: int
    beads: int
    observers_per_realization_s: float


def predict(spec: RunSpec, t: Timings, n_jobs: int = 1) -> Calibration:
    """The wall time of ``granchain run`` of ``spec`` with ``n_jobs`` workers from the timings
    (the cost model, no measurement): start-up, loading the kernels, starting the workers, the
    ensemble's bead-steps at the measured rate (the window following the front at
    WINDOW_SPEED_FACTOR times the sound speed, then the whole chain), the observers, the
    assembly of the run file; the workers as fast as effective_workers says."""
    N = spec.chain.N
    dt = spec.integration.dt
    n_steps = spec.integration.n_steps
    c = sound_speed(spec) if spec.windowed else None
    if c is not None:  # sum over the steps of min(N, a t + b): the window, then the chain
        a, b = 2 * WINDOW_SPEED_FACTOR * c, 200.0
        k_sat = min(n_steps, max(0, int((N - b) / (a * dt))))  # steps before it fills the chain
        per_real = b * k_sat + a * dt * k_sat * (k_sat + 1) / 2 + float(N) * (n_steps - k_sat)
    else:
        per_real = float(N) * n_steps
    R = spec.ensemble.realizations
    total = per_real * R
    jobs = max(1, min(n_jobs, R))
    startup = t.age_s + t.import_s + t.xarray_s + t.screening_s
    # cold: this calibration compiled the kernels (kernels_s), the run will load them from the
    # cache; loading takes about as long as importing numba and the kernel modules (measured)
    load = t.import_s if t.cold else t.kernels_s
    workers = 0.0
    load_in_run = load
    eff = effective_workers(jobs) if jobs > 1 else 1.0
    if jobs > 1:  # each worker starts an interpreter as this one did (its age before the
        # imports), imports granchain and loads its kernels, eff of them at a time
        workers = t.joblib_s + (t.age_s + t.import_s + load) * jobs / eff
        load_in_run = 0.0  # the parent computes nothing: the workers load the kernels
    steps_s = total / t.rate / eff
    observers = t.observers_per_realization_s * R / eff
    assembly = ASSEMBLY_BASE_S + estimate(spec, jobs).parts_bytes / ASSEMBLY_BYTES_PER_S
    seconds = startup + load_in_run + workers + steps_s + observers + assembly
    return Calibration(t.rate, t.steps, t.beads, total, seconds, c is not None, startup,
                       t.kernels_s, t.cold, workers, steps_s, observers, assembly)


def calibrate(spec: RunSpec, n_jobs: int = 1, min_seconds: float = 0.3,
              max_beads: int = 20000) -> Calibration:
    """Time a few hundred steps of realization 0 (over at most ``max_beads`` beads, the whole
    chain every step; with the deviation vector an observable asks for) and its observables once
    each (``measure``), and extrapolate to the wall time of ``granchain run`` (``predict``)."""
    timings, spec = measure(spec, n_jobs, min_seconds, max_beads)
    return predict(spec, timings, n_jobs)


def measure(spec: RunSpec, n_jobs: int = 1, min_seconds: float = 0.3,
            max_beads: int = 20000) -> tuple[Timings, RunSpec]:
    """(the Timings of realization 0 of ``spec`` on at most ``max_beads`` beads, the spec they
    predict: with dt: auto, its dt chosen on the capped chain)."""
    from .._numba_cache import cache_is_cold

    age = _process_age()
    t_import = _timed_import("granular_cli.ensemble.realization", "granular_cli.numerics.stepper")
    cold = cache_is_cold()
    from .. import observe
    from ..physics.boundaries import boundary_of
    from ..physics.initial import initial_state, make_chain
    from ..numerics.stepper import Stepper
    from .timestep import resolve_dt

    cal = spec.model_copy(deep=True)
    cal.chain.N = min(spec.chain.N, max_beads)
    cal.excitation.site = None
    ov = cal.excitation.overlap
    if ov is not None:  # the capped chain: the stretch the bead is chosen in must fit it
        ov.within = min(ov.within, max(0, cal.chain.N // 2 - 1))
    if spec.integration.dt == "auto":  # the pilots on the capped chain choose dt (ValueError)
        cal = resolve_dt(cal)[0]
        spec = spec.model_copy(deep=True)
        spec.integration.dt = cal.integration.dt
    chain = make_chain(cal, 0)
    u, p = initial_state(cal, chain)
    st = Stepper(chain, spec.integration.method, spec.integration.dt, window=False)
    boundary = boundary_of(cal)
    boundary.apply(st)
    if boundary.moves:  # the wall moves, and the observers time a chain that moves
        u[1] = cal.excitation.amplitude
    if cal.dissipation is not None:  # the dashpots' substeps are part of every step
        st.damp(cal.dissipation.gamma, cal.law.contacts_open, cal.dissipation.root)
    tangents = observe.initial_tangents(observe.active(cal), cal, chain, 0)
    if tangents:  # tangent dynamics: time the steps with it
        st.follow(*tangents.values())
    t0 = time.perf_counter()
    st.advance(u, p, 2)  # loads the kernels (compiles them if the cache is cold)
    t_kernels = time.perf_counter() - t0
    steps, elapsed = 0, 0.0
    n = 50
    while elapsed < min_seconds and steps < 100000:
        t0 = time.perf_counter()
        st.advance(u, p, n)
        elapsed += time.perf_counter() - t0
        steps += n
        n *= 2
    first_obs, obs_per_real = _observer_seconds(cal, spec, chain, u, p, tangents)
    jobs = max(1, min(n_jobs, spec.ensemble.realizations))
    t = Timings(age_s=age, import_s=t_import, xarray_s=_timed_import("xarray", "netCDF4"),
                joblib_s=_timed_import("joblib") if jobs > 1 else 0.0,
                screening_s=_screening_seconds(spec), kernels_s=t_kernels + first_obs,
                cold=cold, rate=steps * chain.N / max(elapsed, 1e-9), steps=steps,
                beads=chain.N, observers_per_realization_s=obs_per_real)
    return t, spec


def _fmt_time(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"
