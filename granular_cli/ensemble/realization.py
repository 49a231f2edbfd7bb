"""One realization end to end: integrate from one observation step to the next and record what
the spec asks for (the observables of observe/), with blow-up detection, energy-tolerance
retries at dt / 2, and saved states (resumable, bit-identical to a run that went through).

Realization i depends only on (spec, i): its radii come from SeedSequence([seed, i]), so the
output is the same whatever the number of workers and whichever subset of realizations runs.
"""

from __future__ import annotations

from typing import Generator, Iterator, Optional, Protocol

import numpy as np

from .. import observe
from ..interface.errors import GranchainError
from ..physics.boundaries import boundary_of
from ..physics.initial import initial_state, make_chain, support
from ..numerics.measures import total_energy
from ..interface.names import EXIT_RUN_FAILED
from ..observe.base import Observation
from ..observe.status import BLOWUP_CHECK_STEPS, BLOWUP_ENERGY_ERROR, SUGGEST_DT_TOLERANCE
from .schedule import Schedule
from ..interface.spec import RunSpec
from ..numerics.stepper import Stepper
from .engines import Job, engine_of


class EnergyToleranceError(GranchainError, RuntimeError):
    """A realization's energy error passed integration.energy_tolerance (with strict=True)."""

    exit_code = EXIT_RUN_FAILED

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
    # optional: reached(fraction) is told the fraction of the steps done, now and then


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
    bit-identical to one that ran through.  Its advances go to the spec's engine one at a time
    (``run_together`` hands an engine of batch > 1 the advances of several realizations).
    """
    jobs = realization_jobs(spec, realization, schedule, strict, resumable)
    advance = engine_of(spec).advance_one
    try:
        job = next(jobs)
        while True:
            with np.errstate(all="ignore"):
                advance(*job)
            job = next(jobs)
    except StopIteration as done:
        return done.value


def run_together(spec: RunSpec, resumables: dict, schedule: Optional[Schedule] = None,
                 strict: bool = False) -> Iterator[tuple[int, Optional[dict]]]:
    """Integrate the realizations of ``resumables`` ({i: its Resumable or None}) side by side:
    each advance of the spec's engine takes the next advance of every realization still going
    (engines.Job, as many as there are: the engine's batch is the caller's choice of how many
    to give).  Yields (i, observables) as each finishes, (i, None) for one stopped by a stop
    request (its state saved).  The numbers are those of run_realization, bit for bit: each
    realization's advances are the same, whoever advances them with what.  An exception of
    one (EnergyToleranceError with ``strict``) is raised once the others have ended (finished,
    and yielded, or stopped), as a realization alone raises it after those before it."""
    engine = engine_of(spec)
    going, pending, failed = {}, {}, None
    for i, res in resumables.items():
        going[i] = realization_jobs(spec, i, schedule, strict, res)
    try:
        while going:
            for i in list(going):
                try:
                    pending[i] = next(going[i])
                except StopIteration as done:
                    del going[i]
                    yield i, done.value
                except StopRequested:
                    del going[i]
                    yield i, None
                except Exception as exc:  # the others go on to their end (or their stop)
                    del going[i]
                    failed = failed or exc
            if pending:
                with np.errstate(all="ignore"):
                    engine.advance([pending[i] for i in sorted(pending)])
                pending.clear()
    finally:  # the caller stopped asking: the others end here, unsaved
        for g in going.values():
            g.close()
    if failed is not None:
        raise failed


def realization_jobs(spec: RunSpec, realization: int, schedule: Optional[Schedule] = None,
                     strict: bool = False,
                     resumable: Optional[Resumable] = None) -> Generator[Job, None, dict]:
    """run_realization as a generator: it yields each advance of the integrator as an
    engines.Job for the caller to advance, goes on when resumed, and returns the
    observables."""
    sched = schedule or observe.make_schedule(spec)
    it = spec.integration
    retries = it.retries if it.energy_tolerance is not None else 0
    state = resumable.restore() if resumable is not None else None
    first = int(state["_attempt"]) if state is not None else 0
    for _ in range(first):
        sched = sched.halved()
    for attempt in range(first, retries + 1):
        last = attempt == retries
        run = Attempt(spec, realization, sched, strict=strict and last, abandon=not last,
                      attempt=attempt, resumable=resumable)
        if state is not None:
            run.restore(state)
            state = None
        out = yield from run.jobs()
        if not run.abandoned:
            break
        sched = sched.halved()
    out["dt_used"] = np.array(sched.dt)
    return out


class Attempt:
    """One integration of a realization with the schedule's dt: ``run`` is a loop over the
    observation steps (and the blow-up checks between them) that advances the state, checks
    its energy and records the observables due.  ``abandon``: stop at the first energy check
    over the tolerance (``abandoned``); ``restore``: continue from a saved state of this
    attempt."""

    def __init__(self, spec: RunSpec, realization: int, sched: Schedule, strict: bool = False,
                 abandon: bool = False, attempt: int = 0,
                 resumable: Optional[Resumable] = None):
        self.spec, self.realization, self.sched = spec, realization, sched
        self.strict, self.abandon, self.attempt, self.resumable = strict, abandon, attempt, resumable
        self.chain = chain = make_chain(spec, realization)
        self.u, self.p = initial_state(spec, chain)
        damping = spec.dissipation
        self.damped = damping is not None
        self.stepper = Stepper(chain, spec.integration.method, sched.dt,
                               window=spec.windowed,
                               start=support(self.u, self.p))
        if self.damped:  # dashpots across the closed contacts (the law says if they open)
            self.stepper.damp(damping.gamma, spec.law.contacts_open, damping.root)
        boundary = boundary_of(spec)  # a driven wall: its work W_in enters the energy balance
        boundary.apply(self.stepper)
        self.driven = boundary.moves
        self.drive_energy = boundary.energy_scale(float(chain.K[1]))  # the balance's floor
        self.E0 = total_energy(chain, self.u, self.p)
        self.tol = spec.integration.energy_tolerance
        self.rows = [r for r in observe.ROWS if r.wanted(spec, realization)]
        # the deviation vectors the rows ask for (observable name -> Tangent / TangentSet)
        self.tangents = observe.initial_tangents(self.rows, spec, chain, realization)
        if self.tangents:
            self.stepper.follow(*self.tangents.values())
        self.out = {"blow_up_time": np.array(np.nan), "blow_up_error": np.array(np.nan),
                    "dt_to_try": np.array(np.nan)}
        self.due = {}  # step -> [(row, index in its schedule)]
        for r in self.rows:
            self.out.update(r.allocate(spec, sched, chain))
            r.start(spec, self.out, chain, self.u, self.p)
            for j, s in enumerate(r.steps(sched)):
                self.due.setdefault(int(s), []).append((r, j))
        self.samples = set(int(s) for s in sched.samples)
        self.E = np.zeros(chain.N + 2)
        self.step = 0
        self.abandoned = False
        self.resumed = False
        self.watcher = next((r for r in self.rows if r.watch(spec) is not None), None)

    # -- the concerns, one method each ------------------------------------------------------
    def restore(self, state: dict) -> None:
        """Continue a saved attempt exactly where it stopped."""
        self.u[:], self.p[:] = state["_u"], state["_p"]
        # the union: a state saved with the window, resumed without one, keeps [1, N]
        w, win = state["_window"], self.stepper.window
        win[:] = (min(w[0], win[0]), max(w[1], win[1]))
        self.step, self.E0 = int(state["_step"]), float(state["_E0"])
        if self.driven:
            self.stepper.work[0] = float(state["_work"])
        if self.damped:
            self.stepper.work[1] = float(state["_dissipated"])
        for w in self.tangents.values():
            w.restore(state)
        self.out.update({k: np.array(v) for k, v in state.items() if not k.startswith("_")})
        self.resumed = True

    def save(self) -> None:
        """Save the state (between two advances: a resumed run is bit-identical)."""
        if self.watcher is not None:
            self.watcher.watched(self.out, self.stepper.first_open, self.sched.dt)
        static = observe.not_in_state(self.spec)  # the chain's arrays: allocated on restore
        saved = {k: v for k, v in self.out.items() if k not in static}
        saved.update(_u=self.u, _p=self.p, _window=self.stepper.window.copy(),
                     _step=np.array(self.step), _attempt=np.array(self.attempt),
                     _E0=np.array(self.E0))
        if self.driven:
            saved.update(_work=np.array(self.stepper.work[0]))
        if self.damped:
            saved.update(_dissipated=np.array(self.stepper.work[1]))
        for w in self.tangents.values():
            saved.update(w.saved())
        self.resumable.save(saved)

    def advance(self, target: int) -> Iterator[Job]:
        """The jobs that take the state to step ``target`` (Stepper.jobs)."""
        yield from self.stepper.jobs(self.u, self.p, int(target - self.step), self.step)
        self.step = int(target)

    def check_energy(self) -> tuple[float, float, bool]:
        """(H, relative error, go on?): a blow-up stops the attempt (recorded), and so does an
        error over the tolerance when the attempt may be abandoned."""
        with np.errstate(all="ignore"):
            H = total_energy(self.chain, self.u, self.p)
            if self.driven or self.damped:  # the balance H - H(0) - W_in + W_diss
                W, D = float(self.stepper.work[0]), float(self.stepper.work[1])
                scale = max(abs(self.E0), abs(H), abs(W), abs(D), self.drive_energy)
                err = abs(H - self.E0 - W + D) / scale if scale > 0 else 0.0
            else:
                err = abs(H - self.E0) / self.E0
        if not err <= BLOWUP_ENERGY_ERROR:  # also NaN / inf: stop this realization at once
            self.out["blow_up_time"] = np.array(self.step * self.sched.dt)
            self.out["blow_up_error"] = np.array(err)
            self.out["dt_to_try"] = np.array(suggest_dt(self.sched.dt, err, SUGGEST_DT_TOLERANCE,
                                                        self.stepper.method.order))
            self.abandoned = self.abandon
            return H, err, False
        if self.abandon and not err <= self.tol:
            self.abandoned = True
            return H, err, False
        return H, err, True

    def record(self, H: float, err: float) -> None:
        """Record the observables due at this step."""
        t = self.step * self.sched.dt
        with np.errstate(all="ignore"):  # a state running away records NaN, silently
            obs = Observation(self.spec, self.chain, self.u, self.p, H, err, t, self.E,
                              None, float(self.stepper.work[0]), float(self.stepper.work[1]),
                              tangents=self.tangents)
            for r, j in self.due[self.step]:
                r.record(obs, self.out, j)

    def check_strict(self, err: float) -> None:
        tol = self.tol
        if self.strict and tol is not None and self.step in self.samples and not err <= tol:
            dt = self.sched.dt
            raise EnergyToleranceError(self.realization, self.step * dt, err, tol, dt,
                                       suggest_dt(dt, err, tol, self.stepper.method.order))

    def stop_or_save(self) -> None:
        r = self.resumable
        if r is None:
            return
        reached = getattr(r, "reached", None)  # the progress bar's look into the realization
        if reached is not None:
            reached(self.step / max(self.sched.n_steps, 1))
        stop = r.stop_requested()
        if stop or r.save_due():
            self.save()
            if stop:
                raise StopRequested(self.realization)

    # -- the loop ---------------------------------------------------------------------------
    def jobs(self) -> Generator[Job, None, dict]:
        """Integrate to n_steps, yielding each advance of the state (an engines.Job) for the
        caller to advance; returns the observables (and the run's record) of this attempt."""
        sched = self.sched
        if self.watcher is not None:
            self.stepper.watch(self.watcher.watch(self.spec), self.watcher.unwatched(
                self.out, sched.dt) if self.resumed else None)
        if not self.resumed and 0 in self.due:  # t = 0, before the first step
            self.record(self.E0, 0.0)
        # every realization stops at every step of the schedule (the same integrator calls, so
        # the same numbers whatever it records) and at least every BLOWUP_CHECK_STEPS steps
        checks = np.arange(BLOWUP_CHECK_STEPS, sched.n_steps, BLOWUP_CHECK_STEPS)
        for target in np.union1d(sched.all_steps, checks):
            if target <= self.step:
                continue
            self.stop_or_save()
            yield from self.advance(target)
            H, err, go_on = self.check_energy()
            if not go_on:
                break
            if self.step not in self.due:  # a blow-up check, or a step only others record
                continue
            self.record(H, err)
            self.check_strict(err)
        if self.watcher is not None:
            self.watcher.watched(self.out, self.stepper.first_open, sched.dt)
        return self.out
