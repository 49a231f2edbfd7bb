"""The run pipeline: spec -> checks before any work -> the output's lock -> checkpoint ->
realizations over the backend -> run file; and the status of a spec's outputs, point by point.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Optional, Union

import numpy as np

from ..physics.boundaries import boundary_of
from .. import observe
from .backends import resolve_n_jobs
from .checkpoint import (BadPart, Checkpoint, CheckpointMismatch, OutputLock, StateStore,
                         VersionMismatch, parts_folder, remove_stale_temps)
from .checkpoint import RaiseOnSignals as _RaiseOnSignals
from ..interface.names import BACKENDS
from .outcome import Interrupted, RunFailure, RunResult, storage_failure
from ..interface.spec import RunSpec, SpecError, load_spec
from .store import PartsSource, build_dataset, check_writable, write_atomic
from .sweep import Plan, load_plan, write_index
from ..estimates.timestep import check_time_step


@dataclass(frozen=True)
class RunOptions:
    """How to run (not what: that is the spec): workers, progress, overwriting, strictness,
    waiting for another process, where realizations run, where warnings go, the progress's
    label."""

    n_jobs: Optional[int] = -1
    progress: bool = True
    force: bool = False
    strict: bool = False
    wait: bool = False
    backend: str = "loky"
    scheduler: object = None
    warn: Callable[[str], None] = print
    label: str = "granchain"

    @classmethod
    def of(cls, spec: RunSpec, n_jobs, progress, force, strict, wait, backend, scheduler, warn,
           label) -> "RunOptions":
        """The options of a run of ``spec``, checked (SpecError, one line): the backend and
        scheduler default to the spec's ensemble section."""
        try:
            resolve_n_jobs(n_jobs, 1)
        except ValueError as exc:
            raise SpecError(f"--n-jobs: {exc}") from None
        backend = backend or spec.ensemble.backend
        scheduler = scheduler or spec.ensemble.scheduler
        if backend not in BACKENDS:
            raise SpecError(f"--backend: must be one of {', '.join(BACKENDS)} (got '{backend}')")
        if backend == "dask" and scheduler is None:
            raise SpecError("--backend dask needs --scheduler ADDRESS (or ensemble.scheduler)")
        return cls(n_jobs, progress, force, strict, wait, backend, scheduler, warn,
                   label or "granchain")


def prepare_output(spec: RunSpec, output: Optional[Union[str, Path]] = None,
                   force: bool = False, create: bool = True) -> tuple[Path, bool]:
    """Resolve and check the output path before any work.  Returns (path, already_complete).

    An existing file of the same realizations' identity (merge.output_state) holding the
    spec's realizations is complete; one holding others is reused (an ensemble that grows or
    shrinks); any other existing file is refused unless ``force``.  ``create``: make the
    folder and check it is writable.  Raises SpecError with a one-line message.
    """
    from .merge import difference_from_file, output_state

    path = Path(output if output is not None else spec.output.path)
    if path.is_dir():
        raise SpecError(f"output '{path}' is a folder; give a file name such as {path / 'run.nc'}")
    if path.exists():
        state, _ = output_state(spec, path)
        if state == "complete" and not force:
            return path, True
        if state not in ("complete", "reusable") and not force:
            what = "not a granchain run file"
            if state != "not a run":
                how = difference_from_file(spec, path)
                what = f"a run of a different spec ({how})" if how else "a run of a different spec"
            raise SpecError(f"output '{path}' exists and is {what}; "
                            f"choose another -o PATH or pass --force to overwrite it")
    if not create:
        return path, False
    try:
        check_writable(path)
    except OSError as exc:
        raise SpecError(f"output folder '{path.parent}' is not writable "
                        f"({exc.strerror or exc}); choose another -o PATH") from None
    return path, False


def run(spec: Union[RunSpec, str, Path], output: Optional[Union[str, Path]] = None,
        n_jobs: Optional[int] = -1, progress: bool = True, force: bool = False,
        strict: bool = False, wait: bool = False, backend: Optional[str] = None,
        scheduler=None, warn: Optional[Callable[[str], None]] = None,
        label: Optional[str] = None, join: bool = False) -> RunResult:  # noqa: PLR0913
    """Run the ensemble of ``spec`` (a RunSpec or a YAML path) and write its netCDF file.

    Finished realizations are checkpointed beside the output as they arrive; running again
    after a kill resumes, and an output already complete for this spec is left alone.
    ``strict``: with integration.energy_tolerance, stop at the first realization over it
    (RunFailure, nothing written); otherwise such realizations are flagged in the output.
    ``wait``: wait for another process working on the same output instead of OutputBusy.
    ``backend``/``scheduler`` override ensemble.backend/scheduler ("loky" or "dask").
    SIGINT/SIGTERM: every running realization saves its state, the run raises Interrupted
    (exit 5); the rerun continues each from its state, bit-identical to a run that went
    through.  Bad checkpoint files are reported through ``warn`` (one line each; default:
    collected in the result's ``warnings``), set aside and recomputed.  Disk full, I/O and
    permission errors raise StorageFailure (one line); a resource estimate over what is
    available raises SpecError before any work.  ``label``: the progress's name (a sweep
    point's, e.g. "amplitude=0.1"; default "granchain").  ``join``: work on the output together
    with any other process that joins it (join.py): each computes realizations it claims, the
    one that finds them all done writes the run file.
    """
    if not isinstance(spec, RunSpec):
        spec = load_spec(spec)
    if join and force:
        raise SpecError("--join cannot be combined with --force (it would discard the "
                        "realizations the other processes computed)")
    collected = []
    opts = RunOptions.of(spec, n_jobs, progress, force, strict, wait, backend, scheduler,
                         warn or collected.append, label)
    path, complete = prepare_output(spec, output, force, create=False)
    if complete:
        return _skipped(spec, path)
    for w in _checks_before_work(spec, path, opts):
        opts.warn(w)
    path, _ = prepare_output(spec, output, force)
    if join:
        return _run_joined(spec, path, opts, collected)
    result = _run_alone(spec, output, path, opts)
    result.warnings = tuple(collected)
    return result


def _run_alone(spec: RunSpec, output, path: Path, opts: RunOptions) -> RunResult:
    """The run after its checks, holding the output's lock alone (waiting for it with
    ``opts.wait``): skipped if another process completed the output meanwhile."""
    try:
        with OutputLock(path, wait=opts.wait), _RaiseOnSignals():
            path, complete = prepare_output(spec, output, opts.force)  # another may have won
            if complete:
                return _skipped(spec, path)
            remove_stale_temps(path.parent, path.name)  # of a write that was killed
            return _run_locked(spec, path, opts)
    except OSError as exc:
        raise storage_failure(exc, path, parts_folder(path) if parts_folder(path).exists()
                              else None) from None


def _run_joined(spec: RunSpec, path: Path, opts: RunOptions, collected: list) -> RunResult:
    """run(join=True): join.run_joined with this module's checkpoint and its ordinary run,
    which writes the run file once every part is there."""
    from .join import run_joined

    def setup():
        ran, extra = resolve_ran(spec)
        ckpt, _, states, _ = open_checkpoint(spec, ran, path, opts, exclusive=False,
                                             extra=extra)
        return ran, ckpt, states

    def finish():  # waits for the lock alone; finds every part there (or the file written)
        return _run_alone(spec, path, path, replace(opts, n_jobs=1, progress=False,
                                                    force=False, wait=True))

    try:
        with _RaiseOnSignals():
            result = run_joined(spec, path, opts, setup, finish)
    except OSError as exc:
        raise storage_failure(exc, path, parts_folder(path) if parts_folder(path).exists()
                              else None) from None
    result.warnings = tuple(collected) + tuple(result.warnings)
    return result


def _checks_before_work(spec: RunSpec, path: Path, opts: "RunOptions") -> list[str]:
    """Refuse what cannot work before anything large exists (resources, dt), and return the
    warnings of what will go wrong (the walls, a dt close to the stability limit)."""
    from ..estimates.forecast import wall_warnings
    from ..physics.initial import check_excitation
    from ..estimates.resources import check_resources
    from .files import folder_problem

    problem = folder_problem(path)  # before the disk estimate, which would read 0 B free there
    if problem:
        raise SpecError(f"{problem}; choose another -o PATH")
    check_excitation(spec)  # a mode excitation's frequency inside every realization's spectrum
    warnings = check_resources(spec, path, resolve_n_jobs(opts.n_jobs, spec.ensemble.realizations),
                               local_workers=opts.backend == "loky")
    warnings += wall_warnings(spec)
    warnings += check_time_step(spec)
    return warnings + spec.chain.unused()


def _skipped(spec: RunSpec, path: Path) -> RunResult:
    return RunResult(path=path, status="skipped", realizations=spec.ensemble.realizations,
                     wall_s=0.0)


def resolve_ran(spec: RunSpec):
    """(the spec that runs: dt resolved, the run file's attributes of an automatic dt)."""
    from ..estimates.timestep import resolve_dt

    try:
        ran, choice = resolve_dt(spec)
    except ValueError as exc:
        raise RunFailure(str(exc)) from None
    extra = {}
    if choice is not None:
        extra = {"dt_auto": 1, "dt_pilot_t_max": choice.pilot_t_max,
                 "dt_pilot_energy_error": choice.pilot_error,
                 "dt_pilot_tried": "; ".join(f"dt={d:g}: {e:.2e}" for d, e in choice.tried)}
    return ran, extra


def open_checkpoint(spec: RunSpec, ran: RunSpec, path: Path, opts: RunOptions,
                    exclusive: bool = True, extra: Optional[dict] = None
                    ) -> tuple[Checkpoint, set, StateStore, int]:
    """The checkpoint of ``path`` opened for ``spec``, with the realizations of an existing run
    file of another count read back into it (merge.reuse_run_file; not with --force): (it, the
    realizations of the spec done, where states go, how many of them came from the run file).  ``extra``: the run file's attributes of
    an automatic dt, kept with the spec in the checkpoint (merge.record_source)."""
    from .merge import checkpoint_for, record_source, reuse_run_file

    want = set(spec.ensemble.indices)
    try:
        ckpt = checkpoint_for(spec, path, opts.force)
        ckpt.open(opts.force, ran.to_yaml(), exclusive=exclusive)
        record_source(ckpt, spec, extra or {})
        done = ckpt.scan() & want
    except (CheckpointMismatch, VersionMismatch) as exc:  # the API's one error for bad input
        raise SpecError(str(exc)) from None
    _report_bad(ckpt, path, "is", opts.warn)
    in_checkpoint = len(done)
    if not opts.force:
        reuse_run_file(spec, path, ckpt, done)
    states = StateStore(str(ckpt.folder), ckpt.spec_hash, spec.checkpoint.interval,
                        started=time.time(), accepted=tuple(ckpt.hashes()))
    return ckpt, done, states, len(done) - in_checkpoint


def _run_locked(spec: RunSpec, path: Path, opts: RunOptions) -> RunResult:
    """The run, holding the output's lock: dt, the checkpoint (and the realizations of a run
    file of another count), the realizations not yet done, the run file assembled from the
    parts (twice, if a part went bad meanwhile)."""
    t0 = time.perf_counter()
    ran, extra = resolve_ran(spec)
    indices = list(spec.ensemble.indices)
    ckpt, done, states, reused = open_checkpoint(spec, ran, path, opts, extra=extra)
    resumed = len(done) - reused
    for attempt in range(2):  # a second pass only if a part went bad during assembly
        todo = [i for i in indices if i not in done]
        _compute(ran, todo, done, ckpt, states, opts, len(indices))
        try:
            timing = {"compute_wall_time_s": time.perf_counter() - t0,  # this invocation's
                      "realizations_computed": len(indices) - resumed - reused}
            ds = build_dataset(ran, PartsSource(ckpt, indices), source_spec=spec,
                               extra_attrs={**(extra or {}), **timing})
            write_atomic(ds, path)
            break
        except BadPart as exc:
            if attempt:
                raise RunFailure(f"the checkpoint of '{path}' keeps going bad ({exc}); check the "
                                 f"disk") from None
            done = ckpt.scan() & set(indices)
            _report_bad(ckpt, path, "went", opts.warn)
    result = _result_of(ds, ran, ckpt, path, time.perf_counter() - t0, bool(extra), resumed,
                        reused)
    ckpt.remove(keep=ckpt.present() - set(indices))  # beyond a lowered count: kept
    return result


def _report_bad(ckpt: Checkpoint, path: Path, verb: str, warn) -> None:
    for bad, why in ckpt.bad:
        warn(f"checkpoint file '{bad.name.split('.')[0]}.npz' of '{path}' {verb} bad ({why}); "
             f"moved to '{bad}', recomputing it")


def _result_of(ds, ran: RunSpec, ckpt: Checkpoint, path: Path, wall_s: float, auto: bool,
               resumed: int, reused: int) -> RunResult:
    """What the written run file says of its realizations: over tolerance, blown up, at a
    wall, rerun with a smaller dt."""
    tol = ran.integration.energy_tolerance
    exceeded = tuple(int(i) for i in ds["realization"].values[
        ds["energy_tolerance_exceeded"].values.astype(bool)]) if tol is not None else ()
    real = ds["realization"].values
    bt = ds["blow_up_time"].values
    blown = tuple((int(i), float(bt[k]), float(ds["energy_error_max"].values[k]),
                   float(ckpt.member(int(i), "dt_to_try")))
                  for k, i in enumerate(real) if np.isfinite(bt[k]))
    walls = tuple(int(i) for i in real[observe.reached_wall(ds)])
    retried = tuple(int(i) for k, i in enumerate(real)
                    if ds["dt_used"].values[k] < ran.integration.dt)
    max_err = float(np.max(ds["energy_error_max"].values))
    return RunResult(path=path, status="written", realizations=int(ds.sizes["realization"]),
                     wall_s=wall_s, max_energy_error=max_err, dt=ran.integration.dt,
                     dt_auto=auto, exceeded=exceeded, tolerance=tol, resumed=resumed,
                     reused=reused,
                     blown_up=blown, reached_wall=walls, retried=retried,
                     walls_expected=(ran.output.walls == "expected"  # a drive: at a wall
                                     or boundary_of(ran).moves), model=ran.model,
                     variables=tuple(str(v) for v in ds.data_vars))


def _compute(ran: RunSpec, todo: list, done: set, ckpt: Checkpoint, states: StateStore,
             opts: RunOptions, total: int) -> None:
    """Run the realizations ``todo``, saving each part as it arrives (adds to ``done``);
    ``total``: the realizations of the run (Interrupted if not all are done at the end)."""
    from .backends import iter_realizations, progress_bar
    from .executor import execute

    if not todo:
        return
    R = total
    def running() -> float:  # how far the realizations still computing are
        have = ckpt.present()
        return states.reached(i for i in todo if i not in have)

    with progress_bar(R, len(done), opts.progress, opts.label,
                      "assembling the run file...", running=running) as bar:
        saved, stopped = execute(lambda todo: iter_realizations(
            ran, todo, opts.n_jobs, opts.strict, opts.backend, opts.scheduler, states),
            todo, ckpt, bar=bar)
    done.update(saved)
    if len(done) < R:
        saved = len(ckpt.states())
        mid = f", {saved} unfinished one(s) saved mid-way" if saved else ""
        raise Interrupted(f"stopped by {stopped or 'an interruption'} after {len(done)} "
                          f"of {R} realizations{mid} (kept in {ckpt.folder}); run the same "
                          f"command again to resume")


# -- sweeps and status -----------------------------------------------------------------------

def point_status(spec: RunSpec, path: Path) -> tuple[str, int, int]:
    """(status, realizations done, total) of one run output: complete, partial, pending,
    different spec (an output or checkpoint of another spec is in the way); ", N bad" is added
    where checkpoint parts fail their verification (they will be recomputed), ", N reused from
    the run file" where a run file of another count holds some (a grown ensemble), ", N
    claimed" where processes that --join compute some now.  Reads only."""
    from .merge import checkpoint_for, output_state

    want = set(spec.ensemble.indices)
    R = len(want)
    from_file = set()
    if path.exists():
        state, ident = output_state(spec, path)
        if state == "complete":
            return "complete", R, R
        if state != "reusable":
            return "different spec", 0, R
        from_file = set(ident.indices) & want
    ck = checkpoint_for(spec, path, force=True)
    good, extra = set(), ""
    if ck.folder.exists():
        if not ck.matches():
            return "different spec", 0, R
        good = ck.scan(move_bad=False) & want
        if ck.bad:
            extra += f", {len(ck.bad)} bad"
        mid = len(ck.states() - good - ck.bad_states)
        if mid:
            extra += f", {mid} saved mid-way"
        claimed = len({int(p.name[1:7]) for p in ck.folder.glob("c*.claim")} - good)
        if claimed:
            extra += f", {claimed} claimed"
    if from_file - good:
        extra += f", {len(from_file - good)} reused from the run file"
    n = len(good | from_file)
    return ("partial" if n else "pending") + extra, n, R


def status(plan_or_file, output: Optional[Union[str, Path]] = None) -> list[tuple]:
    """[(point name, params, path, status, done, total)] of a spec or sweep file / Plan."""
    plan = plan_or_file if isinstance(plan_or_file, Plan) else load_plan(plan_or_file, output)
    return [(pt.name, pt.params, pt.path, *point_status(pt.spec, pt.path))
            for pt in plan.points]


def run_plan(plan: Plan, **kwargs) -> list[RunResult]:
    """Run every point of a plan (a sweep, or the points selected of it, or one spec) in
    order; complete points are skipped.  A sweep's index.csv (every point of the sweep) is
    rewritten after each point (also on interruption)."""
    results = []

    def index():
        try:
            write_index(plan, {pt.name: point_status(pt.spec, pt.path)
                               for pt in plan.all_points})
        except OSError as exc:
            raise storage_failure(exc, plan.index_path) from None

    index()
    try:
        for pt in plan.points:
            results.append(run(pt.spec, output=pt.path, label=pt.name if plan.is_sweep else None,
                               **kwargs))
            index()
    finally:
        index()
    return results
