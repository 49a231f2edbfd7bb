"""Where realizations run: in this process, a local joblib (loky) pool, or the workers of a Dask
distributed cluster; and the progress bar over them.  The numbers are the same either way
(realization i depends only on the spec and i)."""

from __future__ import annotations

import os
import sys
from typing import Callable, Iterable, Iterator, Optional

from ..interface.names import BACKENDS
from ..interface.spec import RunSpec


def resolve_n_jobs(n_jobs: Optional[int], n_tasks: int) -> int:
    """-1 or None: all cores this process may use (its CPU affinity and its cgroup's CPU
    quota: resources.available_cpus).  Never more workers than tasks."""
    if n_jobs is None or n_jobs == -1:
        from ..estimates.resources import available_cpus

        n_jobs = available_cpus()
    if n_jobs < 1:
        raise ValueError(f"n_jobs must be -1 (all cores) or >= 1 (got {n_jobs})")
    return max(1, min(n_jobs, n_tasks))


def _results(spec: RunSpec, group: list, schedule, strict: bool,
             states=None) -> Iterator[tuple[int, Optional[dict]]]:
    """The realizations ``group``, side by side where there are several (an engine of
    batch > 1: realization.run_together): (i, observables) as each finishes, or (i, None) for
    one stopped (its state saved).  ``states``: a checkpoint.StateStore (saves, stop requests,
    the parent)."""
    from .realization import StopRequested, run_realization, run_together

    if states is None:
        if len(group) > 1:
            yield from run_together(spec, dict.fromkeys(group), schedule, strict)
            return
        yield group[0], run_realization(spec, group[0], schedule, strict)
        return
    with states.worker() as w:
        if w.stop_requested():
            yield from ((i, None) for i in group)
            return
        if len(group) > 1:
            yield from run_together(spec, {i: w.realization(i) for i in group}, schedule,
                                    strict)
            return
        try:
            res = run_realization(spec, group[0], schedule, strict, w.realization(group[0]))
        except StopRequested:
            res = None
        yield group[0], res


def _task(spec: RunSpec, group: list, schedule, strict: bool, states=None) -> list:
    """``_results`` in a worker, as a list.  A group's realization that fails (an energy
    tolerance with --strict, an error) ends the list as (None, the exception), after the
    results of those that finished before it: the caller saves them, then raises it."""
    out = []
    try:
        out.extend(_results(spec, group, schedule, strict, states))
    except Exception as exc:
        if len(group) == 1:
            raise
        out.append((None, exc))
    return out


def _unpack(done: list) -> Iterator[tuple[int, Optional[dict]]]:
    for i, res in done:
        if i is None:  # a realization of the group failed: the others are saved first
            raise res
        yield i, res


def _groups(spec: RunSpec, todo: list, n_jobs: Optional[int] = None) -> list[list]:
    """``todo`` in groups, each what one task of a worker computes: one realization each for
    an engine of batch 1 (the numba CPU engine); for a larger batch, groups of at most the
    batch, and smaller where that keeps ``n_jobs`` workers busy (None: the batch)."""
    from .engines import engine_of

    size = max(1, int(engine_of(spec).batch))
    if size > 1 and n_jobs is not None and todo:
        size = min(size, -(-len(todo) // resolve_n_jobs(n_jobs, len(todo))))
    return [todo[k:k + size] for k in range(0, len(todo), size)]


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
    from ..observe import make_schedule

    todo = list(todo)
    if not todo:
        return
    sched = make_schedule(spec)
    if backend == "dask":
        yield from _iter_dask(spec, todo, sched, strict, scheduler, states)
        return
    if backend != "loky":
        raise ValueError(f"unknown backend '{backend}' (allowed: {', '.join(BACKENDS)})")
    groups = _groups(spec, todo, n_jobs)
    jobs = resolve_n_jobs(n_jobs, len(groups))
    if jobs == 1:  # in this process: each result as it finishes
        local = states.in_process() if states is not None else None
        for group in groups:
            yield from _results(spec, group, sched, strict, local)
        return
    from joblib import Parallel, delayed

    remote = states.in_workers(parent_pid=os.getpid()) if states is not None else None
    for done in Parallel(n_jobs=jobs, return_as="generator_unordered")(
            delayed(_task)(spec, group, sched, strict, remote) for group in groups):
        yield from _unpack(done)


def _iter_dask(spec, todo, sched, strict, scheduler, states=None):
    from distributed import Client, as_completed

    if scheduler is None:
        raise ValueError("backend dask needs a scheduler address (--scheduler tcp://HOST:PORT)")
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    remote = states.in_workers(parent_pid=None) if states is not None else None
    groups = _groups(spec, todo)
    futures = client.map(_task, [spec] * len(groups), groups, [sched] * len(groups),
                         [strict] * len(groups), [remote] * len(groups), pure=False)
    try:
        for fut in as_completed(futures):
            yield from _unpack(fut.result())
    finally:
        client.cancel(futures)
        if own:
            client.close()


class Progress:
    """Realizations done/total of one run (or sweep point) on stderr.

    On a terminal: a bar labelled ``label`` with the time taken and left, shown for runs longer than
    2 s, and once all are done the line "LABEL: <then>" (e.g. "assembling the run file...")
    while the caller goes on.  Elsewhere (a log file, a pipe, a batch job): no bar and no
    carriage return, but a plain line each time another LOG_FRACTION of the realizations is
    done or LOG_SECONDS have passed since the last line, whichever comes first ("LABEL: 5/16
    realizations, 1 min 2 s, about 2 min 16 s left"), and one line when all are done,
    "LABEL: 16 realizations in 12.3 s" (+ "; <then>").  Nothing when not ``enabled``.
    With ``running`` (the summed fraction of their steps the running realizations have
    reached), the bar on a terminal also moves within them: "2.4/16 realizations".
    """

    DELAY = 2.0  # s before the bar appears
    #: on a terminal, with ``running``: seconds between two looks at how far the running
    #: realizations are (the bar moves within a long realization)
    LOOK_EVERY = 0.5
    #: off a terminal: a line every tenth of the realizations, or every minute
    LOG_FRACTION = 0.1
    LOG_SECONDS = 60.0

    def __init__(self, total: int, initial: int = 0, enabled: bool = True,
                 label: str = "granchain", then: Optional[str] = None, file=None,
                 terminal: Optional[bool] = None,
                 running: Optional[Callable[[], float]] = None):
        import threading
        import time

        self.total, self.initial, self.n = total, initial, initial
        self.enabled, self.label, self.then = enabled, label, then
        self.file = file if file is not None else sys.stderr
        isatty = getattr(self.file, "isatty", None)
        self.terminal = terminal if terminal is not None else bool(isatty and isatty())
        self._t0 = time.perf_counter()
        self._clock = time.perf_counter
        self._logged_n, self._logged_t = initial, self._t0
        self._bar = None
        if enabled and self.terminal:
            from tqdm.auto import tqdm

            count = "{n:.1f}" if running is not None else "{n_fmt}"
            self._bar = tqdm(total=total, initial=initial, unit="realizations", desc=label,
                             file=self.file, delay=self.DELAY, dynamic_ncols=True,
                             bar_format="{l_bar}{bar}| " + count + "/{total_fmt} {unit} "
                                        "[{elapsed}<{remaining}]")
        self._running, self._part = running, 0.0
        self._lock, self._done = threading.Lock(), threading.Event()
        if self._bar is not None and running is not None:
            threading.Thread(target=self._look, name="granchain-progress", daemon=True).start()

    def _look(self) -> None:
        """Every LOOK_EVERY s: the bar at the realizations done plus the fractions the running
        ones have reached (``running()``), never past the next whole one."""
        while not self._done.wait(self.LOOK_EVERY):
            try:
                part = float(self._running())
            except (OSError, ValueError):  # a look that fails only leaves the bar still
                continue
            with self._lock:
                self._part = min(max(part, 0.0), self.total - self.n - 1e-9)
                self._show()

    def _show(self) -> None:
        bar = self._bar
        bar.n = self.n + self._part if self._running is not None else self.n
        if self._clock() - self._t0 < self.DELAY:  # not yet shown: a short run shows none
            return
        bar.refresh()
        bar.last_print_n, bar.last_print_t = bar.n, bar._time()  # shown: close leaves it

    def update(self, n: int = 1) -> None:
        with self._lock:
            self.n += n
            if self._bar is not None:
                self._part = 0.0  # until the next look: the finished one's share is counted
                self._show()
            elif self.enabled and not self.terminal and self.n < self.total:
                self._log()

    def _log(self) -> None:
        """A plain line, where a tenth more of the realizations is done or a minute passed."""
        now = self._clock()
        step = max(1, int(self.LOG_FRACTION * (self.total - self.initial) + 0.5))
        if self.n - self._logged_n < step and now - self._logged_t < self.LOG_SECONDS:
            return
        self._logged_n, self._logged_t = self.n, now
        elapsed = now - self._t0
        done_here = self.n - self.initial
        left = elapsed / done_here * (self.total - self.n) if done_here else float("nan")
        print(f"{self.label}: {self.n}/{self.total} realizations, {_duration(elapsed)}, about "
              f"{_duration(left)} left", file=self.file, flush=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        import time

        self._done.set()
        if self._bar is not None:
            with self._lock:
                self._bar.close()
        if not self.enabled or self.n < self.total:  # stopped: the caller says why
            return
        elapsed = time.perf_counter() - self._t0
        then = f"; {self.then}" if self.then else ""
        if not self.terminal:
            resumed = f" ({self.initial} done before)" if self.initial else ""
            n = self.total
            print(f"{self.label}: {n} realization{'' if n == 1 else 's'}{resumed} in "
                  f"{elapsed:.1f} s{then}", file=self.file, flush=True)
        elif self.then and elapsed >= self.DELAY:  # the bar was shown: say what comes next
            print(f"{self.label}: {self.then}", file=self.file, flush=True)


def _duration(s: float) -> str:
    """12.3 s, 4 min 5 s, 2 h 3 min."""
    if not s == s:
        return "? s"
    if s < 60:
        return f"{s:.1f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60)} s"
    return f"{int(s // 3600)} h {int(s % 3600 // 60)} min"


def progress_bar(total: int, initial: int = 0, enabled: bool = True, label: str = "granchain",
                 then: Optional[str] = None,
                 running: Optional[Callable[[], float]] = None) -> Progress:
    """Progress of ``total`` realizations (``initial`` done already) on stderr: see Progress;
    ``running()``: the summed fractions the running realizations have reached."""
    return Progress(total, initial, enabled, label, then, running=running)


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
