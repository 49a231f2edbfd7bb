"""What a run will need, from its spec alone, before any work: memory per worker, peak memory of
assembling the run file and of analyzing it, disk for the checkpoint parts and the output; and a
compute-time estimate from a short calibration (``calibrate``).

The figures are upper bounds built from the array sizes (float64 = 8 bytes): one realization's
observables (the log-spaced series, the radii, the profiles, gap maps, space-time maps and
velocity snapshots it records), the chain and integrator arrays (12 arrays of N + 2), and a fixed
allowance per Python process for the interpreter, numpy, numba and xarray (``BASE_PROCESS``,
measured by scripts/bench_scale.py).  ``run`` refuses (SpecError, exit 2) what cannot fit in the
memory available or on the output's file system; ``granchain status CONFIG.yaml`` prints them.
"""

from __future__ import annotations

import math
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .spec import RunSpec, SpecError

GiB = 1024 ** 3
MiB = 1024 ** 2
#: resident memory of one granchain process before any array (interpreter, numpy, numba,
#: xarray, netCDF4, dask): measured 150-260 MB by scripts/bench_scale.py; rounded up
BASE_PROCESS = 300 * MiB
#: bead arrays a worker holds: radii, invm, A, delta, invdelta, K, u, p, 3 scratch, E
CHAIN_ARRAYS = 12
#: the observables of a realization exist up to 3 times in a worker (recorded, pickled for the
#: parent, saved as a state) and twice in the parent (received, saved as a part)
WORKER_COPIES = 3
PARENT_COPIES = 2
#: the window front moves at about 1.4 times the long-wave sound speed (measured at the paper's
#: point: 6607 beads per step on average over t <= 1e4, alpha = 2, sound speed 0.47 site per
#: unit time)
WINDOW_SPEED_FACTOR = 1.4


def resolve_n_jobs(n_jobs: Optional[int], n_tasks: int) -> int:
    """-1 or None: all cores.  Never more workers than tasks."""
    if n_jobs is None or n_jobs == -1:
        n_jobs = os.cpu_count() or 1
    if n_jobs < 1:
        raise ValueError(f"n_jobs must be -1 (all cores) or >= 1 (got {n_jobs})")
    return max(1, min(n_jobs, n_tasks))


def _human(b: float) -> str:
    if b >= GiB:
        return f"{b / GiB:.1f} GiB"
    if b >= MiB:
        return f"{b / MiB:.0f} MiB"
    if b >= 1024:
        return f"{b / 1024:.0f} KiB"
    return f"{b:.0f} B"


@dataclass(frozen=True)
class Estimate:
    realization_bytes: int  # one finished realization's observables (= one part on disk)
    state_bytes: int  # one saved state of an unfinished realization
    worker_bytes: int  # peak resident memory of one worker
    main_bytes: int  # of the main process while realizations arrive
    assembly_bytes: int  # of the main process while it writes the run file
    analysis_bytes: int  # of granchain analyze on the run file
    parts_bytes: int  # the checkpoint folder of the whole ensemble
    output_bytes: int  # the run file, before compression (an upper bound)
    n_jobs: int

    @property
    def run_memory(self) -> int:
        return self.n_jobs * self.worker_bytes + self.main_bytes

    @property
    def disk_bytes(self) -> int:
        return self.parts_bytes + self.output_bytes

    def lines(self) -> list[str]:
        return [
            f"memory: {_human(self.worker_bytes)} per worker x {self.n_jobs} + "
            f"{_human(self.main_bytes)} main = {_human(self.run_memory)} while running; "
            f"{_human(self.assembly_bytes)} assembling the run file; "
            f"{_human(self.analysis_bytes)} for granchain analyze",
            f"disk: {_human(self.parts_bytes)} of checkpoint parts "
            f"({_human(self.realization_bytes)} per realization) + up to "
            f"{_human(self.output_bytes)} for the run file (compressed: usually much less)",
        ]


def estimate(spec: RunSpec, n_jobs: int = 1) -> Estimate:
    """The resource estimate of ``spec`` run by ``n_jobs`` workers (a spec with dt: auto is
    estimated with the smallest candidate's grid: an upper bound)."""
    from .schedule import gap_contacts, log_sample_steps, spacetime_beads

    N = spec.chain.N
    R = spec.ensemble.realizations
    it = spec.integration
    if it.dt == "auto":
        from .ensemble import DT_CANDIDATES
        dt = DT_CANDIDATES[-1]
    else:
        dt = it.dt
    n_steps = max(1, int(round(it.t_max / dt)))
    ns = log_sample_steps(n_steps, spec.output.points_per_decade).size
    o = spec.observe
    bead = 8 * (N + 2)
    series = 6 * 8 * ns + bead  # m2, P, h_n0, H, error (+ slack) and the radii
    profiles = len(o.profiles.times) * bead if o.profiles else 0
    gaps = 0
    if o.gaps:
        n_gap = int(math.floor(it.t_max / o.gaps.interval + 1e-9)) + 1  # from t = 0
        nc = gap_contacts(spec).size  # uint8 snapshots and ever-open flags, float first times
        gaps = n_gap * nc + nc + 8 * nc
    maps = vel = 0
    if o.spacetime:
        maps = int(math.floor(it.t_max / o.spacetime.interval + 1e-9)) * 8 * \
            spacetime_beads(spec).size
    if o.velocities:
        vel = len(o.velocities.times) * bead
    n_map = len(set(o.spacetime.realizations)) if o.spacetime else 0
    n_vel = len(set(o.velocities.realizations)) if o.velocities else 0
    if o.lyapunov:  # Lyapunov exponent and the DVD's m2, P and centre, the energy's centre
        series += 5 * 8 * ns + 3 * bead  # + the deviation vector (du, dp) in the state
    dvd = len(o.dvd.times) * (bead + 16) if o.dvd else 0  # xi_n and the energy's front
    per_real = series + profiles + gaps + dvd  # every realization
    largest = per_real + (maps if n_map else 0) + (vel if n_vel else 0)  # the largest one
    parts = R * per_real + n_map * maps + n_vel * vel
    state = largest + 3 * bead
    worker = BASE_PROCESS + CHAIN_ARRAYS * bead + WORKER_COPIES * largest
    main = BASE_PROCESS + PARENT_COPIES * largest + 64 * R  # + a few numbers per realization
    big = max(bead, profiles, gaps, maps, vel, dvd)  # the largest single variable of one part
    assembly = BASE_PROCESS + 4 * big + 8 * 8 * R + 64 * MiB  # + netCDF chunk cache
    analysis = BASE_PROCESS + 3 * big + 5 * 8 * ns * R + 64 * MiB
    return Estimate(per_real, state, worker, main, assembly, analysis, parts,
                    parts + 64 * 1024, max(1, n_jobs))


def available_memory() -> Optional[int]:
    """MemAvailable of /proc/meminfo (bytes), or None where it cannot be read."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def free_disk(path: Path) -> Optional[int]:
    """Free bytes on the file system that holds ``path`` (its nearest existing ancestor)."""
    p = Path(path).absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        return shutil.disk_usage(p).free
    except OSError:
        return None


def _existing_parts(output: Path) -> int:
    from .checkpoint import parts_folder

    folder = parts_folder(output)
    if not folder.is_dir():
        return 0
    return sum(1 for _ in folder.glob("r*.npz"))


def check_resources(spec: RunSpec, output: Path, n_jobs: int,
                    local_workers: bool = True) -> list[str]:
    """Refuse (SpecError, one line) a run whose estimate does not fit the available memory or
    whose checkpoint parts do not fit the free space of the output's file system; return
    warnings (the run file may not fit beside the parts).  ``local_workers``: False for Dask,
    whose workers' memory is not this machine's (only the main process is checked here)."""
    e = estimate(spec, n_jobs)
    mem = available_memory()
    warnings = []
    if mem is not None and not local_workers and max(e.main_bytes, e.assembly_bytes) > mem:
        raise SpecError(f"resources: the main process needs about "
                        f"{_human(max(e.main_bytes, e.assembly_bytes))} of memory but "
                        f"{_human(mem)} is available; reduce chain.N or observe.profiles.times")
    if mem is not None and local_workers and e.run_memory > mem:
        hint = ("reduce chain.N" + (" or observe.profiles.times" if spec.observe.profiles else "")
                + (", or run with fewer -j workers" if n_jobs > 1 else ""))
        raise SpecError(f"resources: the run needs about {_human(e.run_memory)} of memory "
                        f"({n_jobs} worker(s) x {_human(e.worker_bytes)} + the main process) but "
                        f"{_human(mem)} is available; {hint}")
    free = free_disk(Path(output).parent)
    remaining = max(0, spec.ensemble.realizations - _existing_parts(Path(output)))
    need = remaining * e.realization_bytes + e.n_jobs * e.state_bytes
    if free is not None and need > free:
        raise SpecError(f"resources: the checkpoint parts need about {_human(need)} on the file "
                        f"system of '{Path(output).parent}' but {_human(free)} is free; reduce "
                        f"ensemble.realizations, observe.profiles.times or chain.N, or choose "
                        f"another -o PATH")
    if free is not None and need + e.output_bytes > free:
        warnings.append(f"resources: the run file (up to {_human(e.output_bytes)} before "
                        f"compression) may not fit beside the parts on '{Path(output).parent}' "
                        f"({_human(free)} free): the final write could fail (exit 6, parts kept)")
    return warnings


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
    #               (the workers as fast as resources.effective_workers says)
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


def _observer_seconds(cal: RunSpec, spec: RunSpec, chain, u, p, tangent) -> tuple[float, float]:
    """(first-call seconds, seconds per realization of ``spec``) of the energy checks and the
    observables of realization 0, timed once each on the calibration chain and scaled to N."""
    from .measures import total_energy
    from .observables import BLOWUP_CHECK_STEPS, ROWS, Observation
    from .schedule import make_schedule

    sched = make_schedule(cal)
    t0 = time.perf_counter()
    E0 = total_energy(chain, u, p)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    total_energy(chain, u, p)
    t_h = time.perf_counter() - t0
    E = np.zeros(chain.N + 2)
    visits, per_row = set(), 0.0
    for r in (r for r in ROWS if r.wanted(cal, 0)):
        steps = r.steps(sched)
        if len(steps) == 0:
            continue
        visits.update(int(x) for x in steps)
        out = r.allocate(cal, sched, chain)
        best = np.inf
        for k in range(3):  # the first call loads the row's kernels
            obs = Observation(cal, chain, u, p, E0, 0.0, 1.0, E)
            obs.tangent = tangent
            t0 = time.perf_counter()
            try:
                r.record(obs, out, 0)
            except Exception:  # a row that needs its own state: not timed
                best = 0.0
                break
            dt = time.perf_counter() - t0
            if k == 0:
                first += dt
            else:
                best = min(best, dt)
        per_row += len(steps) * best
    t0 = time.perf_counter()
    Observation(cal, chain, u, p, E0, 0.0, 1.0, E).moments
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
    from .api import STABILITY_CHECK_REALIZATIONS
    from .ensemble import initial_state, make_chain

    t = _timed_import("granular_cli.stability")
    from .stability import gershgorin_omega

    t0 = time.perf_counter()
    chain = make_chain(spec, 0)
    gershgorin_omega(chain, initial_state(spec, chain)[0])
    n = min(spec.ensemble.realizations, STABILITY_CHECK_REALIZATIONS)
    return t + n * (time.perf_counter() - t0)


def calibrate(spec: RunSpec, n_jobs: int = 1, min_seconds: float = 0.3,
              max_beads: int = 20000) -> Calibration:
    """Time a few hundred steps of realization 0 (over at most ``max_beads`` beads, the whole
    chain every step; with the deviation vector of observe.lyapunov) and its observables once
    each, and extrapolate to the wall time of ``granchain run``: start-up of the process (its
    age so far and the imports of numba, the kernels, xarray and netCDF4), loading the kernels
    (compiling them when the cache is cold), starting the workers, the steps and observers
    of the ensemble over the workers, and assembling the run file."""
    from ._numba_cache import cache_is_cold

    age = _process_age()
    t_import = _timed_import("granular_cli.ensemble", "granular_cli.stepper")
    cold = cache_is_cold()
    from .ensemble import initial_state, make_chain, resolve_dt
    from .stepper import Stepper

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
    tangent = None
    if spec.observe.lyapunov is not None:  # tangent dynamics: time the steps with it
        from .ensemble import initial_tangent
        tangent = initial_tangent(cal, chain, 0)
        st.follow(tangent)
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
    rate = steps * chain.N / max(elapsed, 1e-9)
    first_obs, obs_per_real = _observer_seconds(cal, spec, chain, u, p, tangent)
    t_kernels += first_obs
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
    R = spec.ensemble.realizations
    total = per_real * R
    jobs = max(1, min(n_jobs, R))
    t_xr = _timed_import("xarray", "netCDF4")
    startup = age + t_import + t_xr + _screening_seconds(spec)
    # cold: this calibration compiled the kernels (t_kernels), the run will load them from the
    # cache; loading takes about as long as importing numba and the kernel modules (measured)
    load = t_import if cold else t_kernels
    workers = 0.0
    load_in_run = load
    eff = effective_workers(jobs) if jobs > 1 else 1.0
    if jobs > 1:  # each worker starts an interpreter as this one did (its age before the
        # imports), imports granchain and loads its kernels, eff of them at a time
        workers = _timed_import("joblib") + (age + t_import + load) * jobs / eff
        load_in_run = 0.0  # the parent computes nothing: the workers load the kernels
    steps_s = total / rate / eff
    observers = obs_per_real * R / eff
    assembly = ASSEMBLY_BASE_S + estimate(spec, jobs).parts_bytes / ASSEMBLY_BYTES_PER_S
    seconds = startup + load_in_run + workers + steps_s + observers + assembly
    return Calibration(rate, steps, chain.N, total, seconds, c is not None, startup, t_kernels,
                       cold, workers, steps_s, observers, assembly)


def _fmt_time(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


def sound_speed(spec: RunSpec) -> Optional[float]:
    """Long-wave sound speed (sites per unit normalized time) of realization 0, from the
    linearized chain: sqrt(k_eff / <m>), 1/k_eff = <1/K_n>; None for F = 0 (no linear sound)."""
    from .chain import build_chain, draw_radii, model_code  # no numba: status stays quick

    if spec.model == "hertz" and not spec.chain.precompression:
        return None
    ch = spec.chain  # an intensive property: 10^5 beads tell it (realization 0's radii)
    c = build_chain(draw_radii(min(ch.N, 100000), ch.alpha, spec.ensemble.seed, 0), ch.alpha,
                    model_code(spec.model, ch.precompression))
    k = c.K[2:-1] if c.N > 1 else c.K[1:]
    m = 1.0 / c.invm[1:-1]
    return float(math.sqrt(1.0 / np.mean(1.0 / k) / np.mean(m)))


#: the forecast keeps the walls this much farther than front speed x t_max
WALL_MARGIN = 0.1


def round_up(x: float) -> int:
    """The smallest round number >= x: two significant digits (4345 -> 4400, 95 -> 95)."""
    if x <= 10:
        return max(1, math.ceil(x))
    step = 10 ** (math.floor(math.log10(x)) - 1)
    return int(math.ceil(x / step - 1e-9) * step)


@dataclass(frozen=True)
class WallForecast:
    """Where the energy front will be at t_max, before any run: it moves at about
    WINDOW_SPEED_FACTOR x the long-wave sound speed (resources.sound_speed)."""
    speed: float  # sites per unit normalized time
    site: int  # the excited bead n0
    distance: int  # sites from n0 to the nearer wall (walls at 0 and N + 1)
    reach: float  # front speed x t_max x (1 + WALL_MARGIN), sites
    t_wall: float  # distance / speed
    t_max: float
    suggested_N: Optional[int]  # the smallest round N with both walls beyond ``reach``;
    #                             None if the given excitation.site is itself too close to 0

    @property
    def reaches(self) -> bool:
        return self.distance <= self.reach

    def line(self) -> str:
        fix = (f"chain.N: {self.suggested_N} would keep both walls beyond front speed x t_max "
               f"+ {WALL_MARGIN:.0%}" if self.suggested_N is not None else
               f"excitation.site must be above {math.ceil(self.reach)} (or leave it out: the "
               f"middle bead)")
        return (f"walls: the energy front (about {self.speed:.2g} sites per unit time, "
                f"{WINDOW_SPEED_FACTOR:g}x the long-wave sound speed) reaches the nearer wall, "
                f"{self.distance} sites from n0 = {self.site}, at about t = {self.t_wall:.2g}, "
                f"before t_max = {self.t_max:g} or within {WALL_MARGIN:.0%} of it: the samples "
                f"after that see the walls (wall_time in the output); {fix}")


def wall_forecast(spec: RunSpec) -> Optional[WallForecast]:
    """The forecast of ``spec``; None where there is no long-wave sound (F = 0: Hertz
    without precompression).  There the spreading is nonlinear and its speed depends on the
    amplitude (no bound from the spec alone), so nothing is forecast; the run's wall_time
    says afterwards whether energy reached a wall."""
    c = sound_speed(spec)
    if c is None or c <= 0:
        return None
    v = WINDOW_SPEED_FACTOR * c
    N, n0, t_max = spec.chain.N, spec.site, spec.integration.t_max
    reach = v * t_max * (1 + WALL_MARGIN)
    distance = min(n0, N + 1 - n0)
    if spec.excitation.site is None:  # n0 = N // 2: both walls beyond reach for N >= 2 reach
        suggested = round_up(2 * math.floor(reach) + 2)
    elif n0 > reach:  # the right wall N + 1 - n0 > reach
        suggested = round_up(n0 + math.floor(reach))
    else:
        suggested = None
    return WallForecast(v, n0, distance, reach, distance / v, t_max, suggested)


def wall_warnings(spec: RunSpec) -> list[str]:
    """[the forecast's line] if the energy front is forecast to reach a wall by t_max."""
    f = wall_forecast(spec)
    return [f.line()] if f is not None and f.reaches else []
