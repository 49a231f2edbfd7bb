"""One realization end to end, and the ensemble over a joblib pool or a Dask cluster.

The driver owns the time grid: it integrates from one observation step to the next (the
integrator synchronizes there) and records what the spec asks for.  Realization i depends only
on (spec, i): its radii come from SeedSequence([seed, i]) (chain.draw_radii), so the output is
bit-identical whatever ``n_jobs`` is and whichever subset of realizations runs.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from typing import Iterable, Iterator, Optional, Protocol

import numpy as np

from .chain import Chain, build_chain, draw_radii, model_code
from .observables import (BLOWUP_CHECK_STEPS, BLOWUP_ENERGY_ERROR, ROWS, SUGGEST_DT_TOLERANCE,
                          Observation)
from .measures import total_energy
from .schedule import Schedule, make_schedule
from .resources import resolve_n_jobs  # noqa: F401 (re-exported)
from .spec import BACKENDS, RunSpec
from .stepper import Stepper, Tangent  # noqa: F401 (re-exported)


def make_chain(spec: RunSpec, realization: int) -> Chain:
    c = spec.chain
    radii = draw_radii(c.N, c.alpha, spec.ensemble.seed, realization)
    return build_chain(radii, c.alpha, model_code(spec.model, c.precompression))


def initial_state(spec: RunSpec, chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Displacement: u_{n0} = u; momentum: du_{n0}/dt = u-dot (p = m du/dt).  All else 0."""
    u = np.zeros(chain.N + 2)
    p = np.zeros(chain.N + 2)
    n0, a = spec.site, spec.excitation.amplitude
    if spec.excitation.kind == "displacement":
        u[n0] = a
    else:
        p[n0] = a / chain.invm[n0]
    return u, p


def initial_tangent(spec: RunSpec, chain: Chain, realization: int) -> "Tangent":
    """w(0) of observe.lyapunov, a unit vector: ``site``, du_{n0} = 1 and everything else 0;
    ``random``, du_n and dp_n standard normal deviates for the beads within half_width of n0
    (the second child of SeedSequence([seed, realization]), whose entropy also draws the
    radii), divided by their norm."""
    lyap = spec.observe.lyapunov
    du, dp = np.zeros(chain.N + 2), np.zeros(chain.N + 2)
    n0 = spec.site
    if lyap.initial == "site":
        du[n0] = 1.0
    else:
        a, b = max(1, n0 - lyap.half_width), min(chain.N, n0 + lyap.half_width)
        seq = np.random.SeedSequence([spec.ensemble.seed, realization]).spawn(2)[1]
        g = np.random.default_rng(seq).standard_normal((2, b - a + 1))
        g /= np.sqrt(np.sum(g * g))
        du[a:b + 1], dp[a:b + 1] = g[0], g[1]
    return Tangent(du, dp)


class EnergyToleranceError(RuntimeError):
    """A realization's energy error passed integration.energy_tolerance (with strict=True)."""

    def __init__(self, realization: int, time: float, error: float, tolerance: float,
                 dt: float, dt_try: float):
        super().__init__(realization, time, error, tolerance, dt, dt_try)
        self.realization, self.time, self.error = realization, time, error
        self.tolerance, self.dt, self.dt_try = tolerance, dt, dt_try

    def __str__(self) -> str:
        return (f"realization {self.realization}: energy error {self.error:.2e} at t = "
                f"{self.time:g} exceeds energy_tolerance {self.tolerance:g} with dt = {self.dt:g}; "
                f"try integration.dt: {self.dt_try:g}")


def suggest_dt(dt: float, error: float, tolerance: float, order: int) -> float:
    """A dt expected to bring the error to half the tolerance (error ~ dt^order), 2 digits."""
    if not np.isfinite(error) or error <= 0:
        return float(f"{dt / 4:.2g}")
    x = dt * min(0.9, (0.5 * tolerance / error) ** (1.0 / order))
    return float(f"{x:.2g}")


class StopRequested(Exception):
    """Raised inside a realization when a stop was requested; its state has been saved."""


class Resumable(Protocol):
    """What the driver needs to save and restore one realization mid-way (checkpoint.py's
    RealizationState implements it with files; None: never save)."""

    def restore(self) -> Optional[dict]: ...
    def stop_requested(self) -> bool: ...
    def save_due(self) -> bool: ...
    def save(self, state: dict) -> None: ...


def run_realization(spec: RunSpec, realization: int, schedule: Optional[Schedule] = None,
                    strict: bool = False, resumable: Optional[Resumable] = None) -> dict:
    """Integrate realization ``realization`` of ``spec``; return its observables as arrays.

    With an ``integration.energy_tolerance`` and ``integration.retries`` = k > 0, an attempt
    whose energy error passes the tolerance (or that blows up) is abandoned at that point and
    the realization starts again with dt halved, at most k times; the observation times stay
    the same, and ``dt_used`` in the result is the step of the attempt kept.  With ``strict``,
    raise EnergyToleranceError at the first sample of the last attempt over the tolerance.

    ``resumable``: the realization continues from its saved state (if any), saves its state
    when ``save_due()`` and, when ``stop_requested()``, saves it and raises StopRequested.
    States are saved between two advances of the integrator, so a resumed realization is
    bit-identical to one that ran through.
    """
    sched = schedule or make_schedule(spec)
    it = spec.integration
    retries = it.retries if it.energy_tolerance is not None else 0
    state = resumable.restore() if resumable is not None else None
    first = int(state["_attempt"]) if state is not None else 0
    for _ in range(first):
        sched = sched.halved()
    for attempt in range(first, retries + 1):
        last = attempt == retries
        out = _attempt(spec, realization, sched, strict and last, abandon=not last,
                       attempt=attempt, resumable=resumable, state=state)
        state = None
        if not out.pop("abandoned"):
            break
        sched = sched.halved()
    out["dt_used"] = np.array(sched.dt)
    return out


def _attempt(spec: RunSpec, realization: int, sched: Schedule, strict: bool,
             abandon: bool, attempt: int = 0, resumable: Optional[Resumable] = None,
             state: Optional[dict] = None) -> dict:
    """One integration of a realization with the schedule's dt: a loop over the observation
    steps that calls the observable rows (observables.ROWS) due at each.  ``abandon``: stop at
    the first energy check over the tolerance and return with ``abandoned`` True.  ``state``:
    continue from a saved state of this attempt."""
    chain = make_chain(spec, realization)
    u, p = initial_state(spec, chain)
    stepper = Stepper(chain, spec.integration.method, sched.dt, window=spec.integration.window,
                      start=spec.site)
    E0 = total_energy(chain, u, p)
    tangent = initial_tangent(spec, chain, realization) if spec.observe.lyapunov else None
    if tangent is not None:
        stepper.follow(tangent)
    tol = spec.integration.energy_tolerance
    rows = [r for r in ROWS if r.wanted(spec, realization)]
    out = {"blow_up_time": np.array(np.nan), "blow_up_error": np.array(np.nan),
           "dt_to_try": np.array(np.nan), "abandoned": False}
    due = {}  # step -> [(row, index in its schedule)]
    for r in rows:
        out.update(r.allocate(spec, sched, chain))
        for j, s in enumerate(r.steps(sched)):
            due.setdefault(int(s), []).append((r, j))
    samples = set(int(s) for s in sched.samples)
    E = np.zeros(chain.N + 2)
    step = 0
    watcher = next((r for r in rows if r.watch(spec) is not None), None)
    if state is not None:  # continue a saved attempt exactly where it stopped
        u[:], p[:] = state["_u"], state["_p"]
        # the union: a state saved with the window, resumed without one, keeps [1, N]
        w = state["_window"]
        stepper.window[:] = (min(w[0], stepper.window[0]), max(w[1], stepper.window[1]))
        step, E0 = int(state["_step"]), float(state["_E0"])
        if tangent is not None:
            tangent.du[:], tangent.dp[:] = state["_du"], state["_dp"]
            tangent.log_norm = float(state["_log_norm"])
        out.update({k: np.array(v) for k, v in state.items() if not k.startswith("_")})
    if watcher is not None:
        stepper.watch(watcher.watch(spec),
                      None if state is None else watcher.unwatched(out, sched.dt))
    if state is None and 0 in due:  # t = 0, before the first step
        obs = Observation(spec, chain, u, p, E0, 0.0, 0.0, E)
        obs.tangent = tangent
        for r, j in due[0]:
            r.record(obs, out, j)
    # every realization stops at every step of the schedule (the same integrator calls, so the
    # same numbers whatever it records) and at least every BLOWUP_CHECK_STEPS steps
    checks = np.arange(BLOWUP_CHECK_STEPS, sched.n_steps, BLOWUP_CHECK_STEPS)
    for target in np.union1d(sched.all_steps, checks):
        if target <= step:
            continue
        if resumable is not None:
            stop = resumable.stop_requested()
            if stop or resumable.save_due():
                if watcher is not None:
                    watcher.watched(out, stepper.first_open, sched.dt)
                saved = {k: v for k, v in out.items() if k not in ("abandoned", "radii")}
                saved.update(_u=u, _p=p, _window=stepper.window.copy(), _step=np.array(step),
                             _attempt=np.array(attempt), _E0=np.array(E0))
                if tangent is not None:
                    saved.update(_du=tangent.du, _dp=tangent.dp,
                                 _log_norm=np.array(tangent.log_norm))
                resumable.save(saved)
                if stop:
                    raise StopRequested(realization)
        with np.errstate(all="ignore"):
            stepper.advance(u, p, int(target - step), step)
        step = int(target)
        t = step * sched.dt
        with np.errstate(all="ignore"):
            H = total_energy(chain, u, p)
        err = abs(H - E0) / E0
        if not err <= BLOWUP_ENERGY_ERROR:  # also NaN / inf: stop this realization at once
            out["blow_up_time"] = np.array(t)
            out["blow_up_error"] = np.array(err)
            out["dt_to_try"] = np.array(suggest_dt(sched.dt, err, SUGGEST_DT_TOLERANCE,
                                                   stepper.method.order))
            out["abandoned"] = abandon
            break
        if abandon and not err <= tol:
            out["abandoned"] = True
            break
        if step not in due:  # a blow-up check, or a step only other realizations record
            continue
        obs = Observation(spec, chain, u, p, H, err, t, E)
        obs.tangent = tangent
        for r, j in due[step]:
            r.record(obs, out, j)
        if strict and tol is not None and step in samples and not err <= tol:
            raise EnergyToleranceError(realization, t, err, tol, sched.dt,
                                       suggest_dt(sched.dt, err, tol, stepper.method.order))
    if watcher is not None:
        watcher.watched(out, stepper.first_open, sched.dt)
    return out


def _task(spec: RunSpec, i: int, schedule: Schedule, strict: bool, states=None):
    """One realization in a worker: (i, observables), or (i, None) if it was stopped (its
    state saved).  ``states``: a checkpoint.StateStore (saves, stop requests, the parent)."""
    if states is None:
        return i, run_realization(spec, i, schedule, strict)
    with states.worker() as w:
        if w.stop_requested():
            return i, None
        try:
            return i, run_realization(spec, i, schedule, strict, w.realization(i))
        except StopRequested:
            return i, None


def iter_realizations(spec: RunSpec, todo: Iterable[int], n_jobs: Optional[int] = -1,
                      strict: bool = False, backend: str = "loky",
                      scheduler=None, states=None) -> Iterator[tuple[int, Optional[dict]]]:
    """Yield (index, observables) of the realizations ``todo`` as they finish, in any order.

    ``states`` (a checkpoint.StateStore): realizations resume from and save their states;
    after a stop request the rest yield (index, None) at once.

    backend "loky": a local joblib pool of ``n_jobs`` processes (1: in this process).
    backend "dask": the workers of the Dask distributed cluster at ``scheduler`` (an address
    such as "tcp://host:8786", or a distributed.Client).  The numbers are the same either way.
    Closing the generator early stops handing out realizations.
    """
    todo = list(todo)
    if not todo:
        return
    sched = make_schedule(spec)
    if backend == "dask":
        yield from _iter_dask(spec, todo, sched, strict, scheduler, states)
        return
    if backend != "loky":
        raise ValueError(f"unknown backend '{backend}' (allowed: {', '.join(BACKENDS)})")
    jobs = resolve_n_jobs(n_jobs, len(todo))
    if jobs == 1:
        local = states.in_process() if states is not None else None
        for i in todo:
            yield _task(spec, i, sched, strict, local)
        return
    from joblib import Parallel, delayed

    remote = states.in_workers(parent_pid=os.getpid()) if states is not None else None
    yield from Parallel(n_jobs=jobs, return_as="generator_unordered")(
        delayed(_task)(spec, i, sched, strict, remote) for i in todo)


def _iter_dask(spec, todo, sched, strict, scheduler, states=None):
    from distributed import Client, as_completed

    if scheduler is None:
        raise ValueError("backend dask needs a scheduler address (--scheduler tcp://HOST:PORT)")
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    remote = states.in_workers(parent_pid=None) if states is not None else None
    futures = client.map(_task, [spec] * len(todo), todo, [sched] * len(todo),
                         [strict] * len(todo), [remote] * len(todo), pure=False)
    try:
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.cancel(futures)
        if own:
            client.close()


class Progress:
    """Realizations done/total of one run (or sweep point) on stderr.

    On a terminal: a bar labelled ``label`` with the time taken and left, shown for runs longer than
    2 s, and once all are done the line "LABEL: <then>" (e.g. "assembling the run file...")
    while the caller goes on.  Elsewhere (a log file, a pipe): no bar, one line when all are
    done, "LABEL: 16 realizations in 12.3 s" (+ "; <then>").  Nothing when not ``enabled``.
    """

    DELAY = 2.0  # s before the bar appears

    def __init__(self, total: int, initial: int = 0, enabled: bool = True,
                 label: str = "granchain", then: Optional[str] = None, file=None,
                 terminal: Optional[bool] = None):
        import time

        self.total, self.initial, self.n = total, initial, initial
        self.enabled, self.label, self.then = enabled, label, then
        self.file = file if file is not None else sys.stderr
        isatty = getattr(self.file, "isatty", None)
        self.terminal = terminal if terminal is not None else bool(isatty and isatty())
        self._t0 = time.perf_counter()
        self._bar = None
        if enabled and self.terminal:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=total, initial=initial, unit="realizations", desc=label,
                             file=self.file, delay=self.DELAY, dynamic_ncols=True,
                             bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} {unit} "
                                        "[{elapsed}<{remaining}]")

    def update(self, n: int = 1) -> None:
        self.n += n
        if self._bar is not None:
            self._bar.update(n)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        import time

        if self._bar is not None:
            self._bar.close()
        if not self.enabled or self.n < self.total:  # stopped: the caller says why
            return
        elapsed = time.perf_counter() - self._t0
        then = f"; {self.then}" if self.then else ""
        if not self.terminal:
            resumed = f" ({self.initial} from the checkpoint)" if self.initial else ""
            n = self.total
            print(f"{self.label}: {n} realization{'' if n == 1 else 's'}{resumed} in "
                  f"{elapsed:.1f} s{then}", file=self.file, flush=True)
        elif self.then and elapsed >= self.DELAY:  # the bar was shown: say what comes next
            print(f"{self.label}: {self.then}", file=self.file, flush=True)


def progress_bar(total: int, initial: int = 0, enabled: bool = True, label: str = "granchain",
                 then: Optional[str] = None) -> Progress:
    """Progress of ``total`` realizations (``initial`` done already) on stderr: see Progress."""
    return Progress(total, initial, enabled, label, then)


def run_realizations(spec: RunSpec, realizations: Optional[Iterable[int]] = None,
                     n_jobs: Optional[int] = -1, progress: bool = True,
                     strict: bool = False) -> dict[int, dict]:
    """Run the given realizations (default: all) locally; {index: observables}.  No I/O."""
    todo = list(range(spec.ensemble.realizations) if realizations is None else realizations)
    results: dict[int, dict] = {}
    with progress_bar(len(todo), 0, progress) as bar:
        for i, res in iter_realizations(spec, todo, n_jobs, strict):
            results[i] = res
            bar.update(1)
    return results


#: dt: auto tries these (largest first) and keeps the largest whose pilot passes
DT_CANDIDATES = (1.0, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1, 0.075, 0.05, 0.03, 0.02, 0.01, 0.005, 0.002,
                 0.001)
PILOT_T_MAX = 500.0  # pilot length (normalized time), or t_max if shorter
PILOT_SAFETY = 0.5  # the pilot's largest energy error must stay below safety * tolerance


@dataclass(frozen=True)
class DtChoice:
    dt: float
    pilot_t_max: float
    pilot_error: float
    tried: tuple  # (dt, pilot error) pairs, largest dt first


def resolve_dt(spec: RunSpec) -> tuple[RunSpec, Optional[DtChoice]]:
    """For ``dt: auto``, pick the largest candidate dt whose pilot run stays under tolerance.

    Pilot: realization 0 of the spec up to min(t_max, PILOT_T_MAX), largest energy error over
    the log-spaced samples must be <= PILOT_SAFETY * energy_tolerance (a pilot that blows up
    fails).  Candidates beyond the method's linear stability limit for the chain are skipped.
    Returns the spec with the chosen dt (unchanged if dt is a number) and the choice.
    """
    it = spec.integration
    if it.dt != "auto":
        return spec, None
    from .stability import dt_limit

    tol = it.energy_tolerance
    t_pilot = min(it.t_max, PILOT_T_MAX)
    chain = make_chain(spec, 0)
    lim = dt_limit(chain, initial_state(spec, chain)[0], it.method)
    tried = []
    for dt in DT_CANDIDATES:
        if dt > t_pilot or (lim is not None and dt > lim.dt_unstable):
            continue
        pilot = spec.model_copy(deep=True)
        pilot.integration.dt = dt
        pilot.integration.t_max = t_pilot
        pilot.integration.retries = 0  # the pilot judges this dt, not a halved one
        pilot.observe = type(spec.observe)()
        with np.errstate(all="ignore"):
            r = run_realization(pilot, 0)
        err = float(np.nanmax(r["energy_error"])) if np.isnan(r["blow_up_time"]) else np.inf
        tried.append((dt, err))
        if np.isfinite(err) and err <= PILOT_SAFETY * tol:
            break
    else:
        raise ValueError(f"dt: auto found no dt >= {DT_CANDIDATES[-1]} with a pilot energy error "
                         f"<= {PILOT_SAFETY * tol:g}; give integration.dt explicitly")
    chosen = spec.model_copy(deep=True)
    chosen.integration.dt = dt
    if chosen.integration.t_max < dt:
        chosen.integration.t_max = dt
    return chosen, DtChoice(dt, t_pilot, err, tuple(tried))
