"""The public Python API: everything the CLI does, callable from Python.

    import granular_cli as gc
    spec = gc.load_spec("configs/quickstart.yaml")
    result = gc.run(spec, output="results/quick.nc")
    ds = xarray.open_dataset(result.path)
"""

from __future__ import annotations

import errno
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Optional, Union

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

    from .analysis import AnalysisParams

from .errors import AnalysisError
from .names import EXIT_INTERRUPTED, EXIT_RUN_FAILED, EXIT_STORAGE
from .checkpoint import (BadPart, Checkpoint, CheckpointMismatch, OutputBusy,  # noqa: F401
                         OutputLock, StateStore, VersionMismatch, parts_folder,
                         remove_stale_temps)
from .spec import BACKENDS, RunSpec, SpecError, load_spec
from .store import PartsSource, build_dataset, check_writable, read_spec_hash, write_atomic

# numba (ensemble, stability), xarray and statsmodels (analysis) load on first use, so that
# ``granchain status`` answers at Python start-up speed
from .backends import resolve_n_jobs
from .timestep import check_time_step
from .sweep import Plan, load_plan, natural_key, write_index


class AnalysisIncomplete(AnalysisError):
    """Some run files of a sweep folder could not be analyzed; the others were (``done``,
    as analyze_files returns it).  ``failures``: one line per file that was left out."""

    def __init__(self, done: list, failures: list[str]):
        self.done, self.failures = done, failures
        super().__init__(f"{len(failures)} of {len(done) + len(failures)} run file(s) not "
                         f"analyzed: {failures[-1]}")


class RunFailure(RuntimeError):
    """The run stopped (e.g. --strict and an energy error over tolerance); one-line message."""

    exit_code = EXIT_RUN_FAILED


class Interrupted(RuntimeError):
    """SIGINT/SIGTERM: finished realizations are kept; rerunning the command resumes."""

    exit_code = EXIT_INTERRUPTED


def plural(n: int, word: str) -> str:
    """'1 realization', '3 realizations'."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def shown(items, limit: int = 10) -> str:
    """A list for a message, cut after ``limit`` items with a count of the rest:
    '[0, 1, 2]'; 16 items: '[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, ... and 6 more]'."""
    items = list(items)
    head = ", ".join(str(i) for i in items[:limit])
    more = len(items) - limit
    return f"[{head}, ... and {more} more]" if more > 0 else f"[{head}]"


@dataclass
class RunResult:
    path: Path
    status: str  # "written" | "skipped" (an existing output of the same spec)
    realizations: int
    wall_s: float
    max_energy_error: float
    dt: Optional[float] = None
    dt_auto: bool = False
    exceeded: tuple = ()  # realizations over integration.energy_tolerance
    tolerance: Optional[float] = None
    resumed: int = 0  # realizations taken from a checkpoint
    blown_up: tuple = ()  # (realization, time, error, dt to try) of realizations that blew up
    reached_wall: tuple = ()  # realizations whose energy reached a wall
    retried: tuple = ()  # realizations rerun with a smaller dt (integration.retries)
    warnings: tuple = ()

    def summary(self) -> str:
        if self.status == "skipped":
            return f"{self.path}: already complete for this spec, nothing to do"
        resumed = f" ({self.resumed} from the checkpoint)" if self.resumed else ""
        s = (f"wrote {self.path}: {plural(self.realizations, 'realization')}{resumed} "
             f"in {self.wall_s:.1f} s, "
             f"dt {self.dt:g}{' (auto)' if self.dt_auto else ''}, "
             f"largest energy_error {self.max_energy_error:.2e}")
        if self.tolerance is not None:
            s += (f"; {len(self.exceeded)} realization(s) over energy_tolerance "
                  f"{self.tolerance:g}" + (f": {shown(self.exceeded)}" if self.exceeded
                                           else ""))
        if self.retried:
            s += (f"; {len(self.retried)} realization(s) rerun with a smaller dt: "
                  f"{shown(self.retried)}")
        if self.reached_wall:
            s += (f"; energy reached a wall in {len(self.reached_wall)} realization(s): "
                  f"{shown(self.reached_wall)}")
        if self.blown_up:
            s += f"; {len(self.blown_up)} realization(s) blew up"
        return s

    def warning_lines(self) -> list[str]:
        """One line per kind of trouble, printed on stderr even with -q: realizations over
        integration.energy_tolerance (also after their smaller-dt reruns), energy at a wall,
        blow-ups."""
        lines = []
        R = self.realizations
        if self.exceeded:
            again = sorted(set(self.exceeded) & set(self.retried))
            after = (f", {len(again)} of them also after rerunning with a smaller dt "
                     f"(integration.retries)" if again else "")
            lines.append(f"{self.path}: {len(self.exceeded)} of {plural(R, 'realization')} "
                         f"exceeded energy_tolerance {self.tolerance:g}{after}: "
                         f"{shown(self.exceeded)} (energy_tolerance_exceeded in the output); "
                         f"use a smaller integration.dt")
        if self.reached_wall:
            lines.append(f"{self.path}: energy reached a wall in {len(self.reached_wall)} of "
                         f"{plural(R, 'realization')}: {shown(self.reached_wall)} (wall_time in "
                         f"the output); the chain is too short for t_max")
        if self.blown_up:
            lines.append(f"{self.path}: {len(self.blown_up)} of {plural(R, 'realization')} blew "
                         f"up: {shown(b[0] for b in self.blown_up)} (blow_up_time in the "
                         f"output)")
        return lines

    def problems(self) -> list[str]:
        """One line per blown-up realization (the run's other realizations are kept)."""
        return [f"realization {i} blew up at t = {t:g} (energy error {e:.2e}); its later "
                f"samples are NaN; try integration.dt: {d:g}" for i, t, e, d in self.blown_up]


def prepare_output(spec: RunSpec, output: Optional[Union[str, Path]] = None,
                   force: bool = False, create: bool = True) -> tuple[Path, bool]:
    """Resolve and check the output path before any work.  Returns (path, already_complete).

    An existing file made from the same spec (same spec_hash) is complete; any other existing
    file is refused unless ``force``.  ``create``: make the folder and check it is writable.
    Raises SpecError with a one-line message.
    """
    path = Path(output if output is not None else spec.output.path)
    if path.is_dir():
        raise SpecError(f"output '{path}' is a folder; give a file name such as {path / 'run.nc'}")
    if path.exists():
        h = read_spec_hash(path)
        if h == spec.physics_hash() and not force:
            return path, True
        if not force:
            what = "a run of a different spec" if h else "not a granchain run file"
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


class StorageFailure(RuntimeError):
    """A file could not be written or read (disk full, I/O or permission error): one line
    naming the path and the cause; finished realizations are kept, a rerun resumes."""

    exit_code = EXIT_STORAGE


def storage_failure(exc: BaseException, path, folder=None) -> StorageFailure:
    where = getattr(exc, "filename", None) or path
    cause = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
    if getattr(exc, "errno", None) == errno.ENOSPC:
        cause = "no space left on device"
    kept = (f"; finished realizations are kept in '{folder}'; fix it and run the same command "
            f"again to resume") if folder else "; fix it and run the same command again"
    return StorageFailure(f"cannot write '{where}': {cause}{kept}")


class _OnSignals:
    """While active (in the main thread), SIGINT and SIGTERM call ``_handler`` instead of
    killing the process; the previous handlers come back on exit, so these nest."""

    def __enter__(self):
        self._old = {}
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)

    def _handler(self, signum, frame):
        raise NotImplementedError


class _StopOnSignals(_OnSignals):
    """While realizations run: a signal sets ``requested`` and calls ``on_stop`` (which tells
    the workers: they save their states and return); a second SIGINT raises KeyboardInterrupt
    as usual."""

    def __init__(self, on_stop=None):
        self.requested = None
        self.on_stop = on_stop

    def _handler(self, signum, frame):
        if self.requested is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.requested = signal.Signals(signum).name
        if self.on_stop is not None:
            self.on_stop()


class _RaiseOnSignals(_OnSignals):
    """Outside the computation (dt pilots, scanning, assembly): a signal raises Interrupted at
    once (a half-written file is removed; parts are kept), so the exit code is 5 there too.
    _compute's _StopOnSignals takes over while realizations run."""

    def _handler(self, signum, frame):
        raise Interrupted(f"stopped by {signal.Signals(signum).name} (finished realizations are "
                          f"kept); run the same command again to resume")


def run(spec: Union[RunSpec, str, Path], output: Optional[Union[str, Path]] = None,
        n_jobs: Optional[int] = -1, progress: bool = True, force: bool = False,
        strict: bool = False, wait: bool = False, backend: Optional[str] = None,
        scheduler=None, warn: Optional[Callable[[str], None]] = None,
        label: Optional[str] = None) -> RunResult:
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
    point's, e.g. "amplitude=0.1"; default "granchain").
    """
    if not isinstance(spec, RunSpec):
        spec = load_spec(spec)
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
    path, complete = prepare_output(spec, output, force, create=False)
    if complete:
        return _skipped(spec, path)
    from .forecast import wall_warnings
    from .resources import check_resources
    warnings = check_resources(spec, path, resolve_n_jobs(n_jobs, spec.ensemble.realizations),
                               local_workers=backend == "loky")  # before anything large exists
    warnings += wall_warnings(spec)
    warnings += check_time_step(spec)  # refuses before anything is created
    collected = []
    warn = warn or collected.append
    for w in warnings:
        warn(w)
    path, _ = prepare_output(spec, output, force)
    try:
        with OutputLock(path, wait=wait), _RaiseOnSignals():
            path, complete = prepare_output(spec, output, force)  # another process may have won
            if complete:
                return _skipped(spec, path)
            remove_stale_temps(path.parent, path.name)  # of a write that was killed
            result = _run_locked(spec, path, n_jobs, progress, force, strict, backend,
                                 scheduler, warn, label or "granchain")
    except OSError as exc:
        raise storage_failure(exc, path, parts_folder(path) if parts_folder(path).exists()
                              else None) from None
    result.warnings = tuple(collected)
    return result


def _skipped(spec: RunSpec, path: Path) -> RunResult:
    return RunResult(path, "skipped", spec.ensemble.realizations, 0.0, float("nan"))


def _run_locked(spec, path, n_jobs, progress, force, strict, backend, scheduler,
                warn, label="granchain") -> RunResult:
    from .timestep import resolve_dt

    t0 = time.perf_counter()
    try:
        ran, choice = resolve_dt(spec)
    except ValueError as exc:
        raise RunFailure(str(exc)) from None
    extra = {}
    if choice is not None:
        extra = {"dt_auto": 1, "dt_pilot_t_max": choice.pilot_t_max,
                 "dt_pilot_energy_error": choice.pilot_error,
                 "dt_pilot_tried": "; ".join(f"dt={d:g}: {e:.2e}" for d, e in choice.tried)}
    R = spec.ensemble.realizations
    try:
        ckpt = Checkpoint(path, spec.physics_hash(), discard_other_versions=force)
        ckpt.open(force, ran.to_yaml())
        done = ckpt.scan() & set(range(R))
    except (CheckpointMismatch, VersionMismatch) as exc:
        raise SpecError(str(exc)) from None
    for bad, why in ckpt.bad:
        warn(f"checkpoint file '{bad.name.split('.')[0]}.npz' of '{path}' is bad ({why}); "
             f"moved to '{bad}', recomputing it")
    resumed = len(done)
    states = StateStore(str(ckpt.folder), spec.physics_hash(), spec.checkpoint.interval,
                        started=time.time())
    for attempt in range(2):  # a second pass only if a part went bad during assembly
        todo = [i for i in range(R) if i not in done]
        _compute(ran, todo, done, ckpt, states, R, n_jobs, progress, strict, backend, scheduler,
                 label)
        try:
            ds = build_dataset(ran, PartsSource(ckpt, range(R)), source_spec=spec,
                               extra_attrs=extra)
            write_atomic(ds, path)
            break
        except BadPart as exc:
            if attempt:
                raise RunFailure(f"the checkpoint of '{path}' keeps going bad ({exc}); check the "
                                 f"disk") from None
            done = ckpt.scan() & set(range(R))
            for bad, why in ckpt.bad:
                warn(f"checkpoint file '{bad.name.split('.')[0]}.npz' of '{path}' went bad "
                     f"({why}); moved to '{bad}', recomputing it")
    tol = ran.integration.energy_tolerance
    exceeded = tuple(int(i) for i in ds["realization"].values[
        ds["energy_tolerance_exceeded"].values.astype(bool)]) if tol is not None else ()
    real = ds["realization"].values
    bt = ds["blow_up_time"].values
    blown = tuple((int(i), float(bt[k]), float(ds["energy_error_max"].values[k]),
                   float(ckpt.member(int(i), "dt_to_try")))
                  for k, i in enumerate(real) if np.isfinite(bt[k]))
    walls = tuple(int(i) for k, i in enumerate(real) if np.isfinite(ds["wall_time"].values[k]))
    retried = tuple(int(i) for k, i in enumerate(real)
                    if ds["dt_used"].values[k] < ran.integration.dt)
    max_err = float(np.max(ds["energy_error_max"].values))
    ckpt.remove()
    return RunResult(path, "written", R, time.perf_counter() - t0, max_err, ran.integration.dt,
                     choice is not None, exceeded, tol, resumed, blown, walls, retried)


def _compute(ran, todo, done, ckpt, states, R, n_jobs, progress, strict, backend, scheduler,
             label="granchain"):
    """Run the realizations ``todo``, saving each part as it arrives (adds to ``done``)."""
    from .backends import iter_realizations, progress_bar
    from .realization import EnergyToleranceError

    if not todo:
        return
    with _StopOnSignals(on_stop=ckpt.request_stop) as stop, \
            progress_bar(R, len(done), progress, label, "assembling the run file...") as bar:
        gen = iter_realizations(ran, todo, n_jobs, strict, backend, scheduler, states)
        try:
            for i, res in gen:  # after a stop request the rest return (i, None) at once
                if res is None:
                    continue
                ckpt.save(i, res)
                done.add(i)
                bar.update(1)
        except EnergyToleranceError as exc:
            raise RunFailure(str(exc)) from None
        except OSError:
            raise
        except Exception:
            if not stop.requested:  # a worker hit by the same signal: treat as the stop
                raise
        finally:
            gen.close()
            if stop.requested:
                ckpt.clear_stop()
    if len(done) < R:
        saved = len(ckpt.states())
        mid = f", {saved} unfinished one(s) saved mid-way" if saved else ""
        raise Interrupted(f"stopped by {stop.requested or 'an interruption'} after {len(done)} "
                          f"of {R} realizations{mid} (kept in {ckpt.folder}); run the same "
                          f"command again to resume")


# -- sweeps and status -----------------------------------------------------------------------

def point_status(spec: RunSpec, path: Path) -> tuple[str, int, int]:
    """(status, realizations done, total) of one run output: complete, partial, pending,
    different spec (an output or checkpoint of another spec is in the way); ", N bad" is added
    where checkpoint parts fail their verification (they will be recomputed).  Reads only."""
    R = spec.ensemble.realizations
    h = spec.physics_hash()
    if path.exists():
        return ("complete", R, R) if read_spec_hash(path) == h else ("different spec", 0, R)
    ck = Checkpoint(path, h, discard_other_versions=True)
    if ck.folder.exists():
        if ck.stored_hash() != h:
            return "different spec", 0, R
        good = ck.scan(move_bad=False) & set(range(R))
        n = len(good)
        st = "partial" if n else "pending"
        if ck.bad:
            st += f", {len(ck.bad)} bad"
        mid = len(ck.states() - good - ck.bad_states)
        if mid:
            st += f", {mid} saved mid-way"
        return st, n, R
    return "pending", 0, R


def status(plan_or_file, output: Optional[Union[str, Path]] = None) -> list[tuple]:
    """[(point name, params, path, status, done, total)] of a spec or sweep file / Plan."""
    plan = plan_or_file if isinstance(plan_or_file, Plan) else load_plan(plan_or_file, output)
    return [(pt.name, pt.params, pt.path, *point_status(pt.spec, pt.path))
            for pt in plan.points]


def run_plan(plan: Plan, **kwargs) -> list[RunResult]:
    """Run every point of a plan (a sweep or one spec) in order; complete points are
    skipped.  A sweep's index.csv is rewritten after each point (also on interruption)."""
    results = []

    def index():
        try:
            write_index(plan, {pt.name: point_status(pt.spec, pt.path) for pt in plan.points})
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


def load_partial(path: Union[str, Path]) -> "xr.Dataset":
    """The run Dataset of the realizations finished so far, from the checkpoint beside
    ``path`` (attribute ``partial`` = 1, ``realizations_done``), read lazily (bounded memory);
    parts that fail their verification are left out.  Raises AnalysisError."""
    import yaml

    from .spec import spec_from_dict

    path = Path(path)
    folder = Checkpoint(path, "").folder
    try:
        spec_text = (folder / "spec.yaml").read_text()
        h = (folder / "spec_hash").read_text().strip()
    except OSError:
        raise AnalysisError(f"run file '{path}' does not exist, nor a checkpoint of it") from None
    ran = spec_from_dict(yaml.safe_load(spec_text))
    ck = Checkpoint(path, h, discard_other_versions=True)
    done = sorted(ck.scan(move_bad=False) & set(range(ran.ensemble.realizations)))
    if not done:
        raise AnalysisError(f"the checkpoint of '{path}' holds no finished realization yet")
    ds = build_dataset(ran, PartsSource(ck, done))
    ds.attrs.update(spec_hash=h, partial=1, realizations_done=len(done))
    return ds


def _open_run(path: Path, kind: str = "run") -> "xr.Dataset":
    """Open a run (or analysis) file lazily: arrays are read when reduced."""
    import xarray as xr

    if kind == "run" and not path.exists():
        return load_partial(path)
    if not path.is_file():
        raise AnalysisError(f"{kind} file '{path}' does not exist")
    try:
        return xr.open_dataset(path) if kind == "run" else xr.load_dataset(path)
    except Exception as exc:
        raise AnalysisError(f"'{path}' {_not_readable(path, exc)}") from None


#: the first bytes of a netCDF file: classic/64-bit offset ("CDF") or netCDF-4 (HDF5)
NETCDF_SIGNATURES = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def _not_readable(path: Path, exc: BaseException) -> str:
    """Why a file could not be opened as netCDF, in words."""
    if isinstance(exc, PermissionError):
        return "cannot be read: permission denied"
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError as e:
        return f"cannot be read: {e.strerror or e}"
    if not head:
        return "is an empty file, not a netCDF file"
    if not head.startswith(NETCDF_SIGNATURES):
        return ("is not a netCDF file (it does not begin with a netCDF or HDF5 signature); "
                "give a run file written by granchain run")
    return ("is a netCDF file that cannot be read: truncated or damaged (e.g. a copy that did "
            "not finish); make it again")


def default_analysis_path(run_path: Union[str, Path]) -> Path:
    p = Path(run_path)
    return p.with_name(p.stem + "_analysis.nc")


def analyze_files(runs, output: Optional[Union[str, Path]] = None,
                  params: Optional["AnalysisParams"] = None) -> list[tuple[Path, "xr.Dataset"]]:
    """Analyze run files; write one analysis file per run.  Returns [(path, analysis)].

    One run: ``output`` is the analysis file (default RUN_analysis.nc beside the run).  Several
    runs (or a sweep folder, standing for its run files): ``output`` is a folder (default:
    beside each run).  All inputs are checked before
    anything is written.  Raises AnalysisError (one line) on bad input.
    """
    expanded, from_folder = [], set()
    for r in map(Path, runs):  # a sweep folder stands for its run files, in numeric order
        if r.is_dir():
            found = sorted((p for p in r.glob("*.nc") if not p.stem.endswith("_analysis")),
                           key=natural_key)
            if not found:
                raise AnalysisError(f"folder '{r}' holds no run files (*.nc)")
            expanded += found
            from_folder.update(found)
        else:
            expanded.append(r)
    runs = expanded
    if not runs:
        raise AnalysisError("give at least one run file")
    if output is not None and len(runs) > 1 and Path(output).suffix == ".nc":
        raise AnalysisError("with several run files, -o must name a folder, not a .nc file")
    dests = []
    for r in runs:
        if output is None:
            dest = default_analysis_path(r)
        elif len(runs) == 1 and Path(output).suffix == ".nc":
            dest = Path(output)
        else:
            dest = Path(output) / default_analysis_path(r).name
        if dest.resolve() == r.resolve():
            raise AnalysisError(f"analysis output '{dest}' would overwrite its run file")
        if dest in dests:
            raise AnalysisError(f"two runs would write the same analysis file '{dest}'; "
                                f"analyze them into different -o folders")
        dests.append(dest)
    import netCDF4

    from .store import CHUNK_CACHE

    cache = netCDF4.get_chunk_cache()  # read in order, each chunk once: a small cache is enough
    netCDF4.set_chunk_cache(CHUNK_CACHE, cache[1], cache[2])
    try:
        done, failures = _analyze_each(runs, dests, from_folder, params)
    finally:
        netCDF4.set_chunk_cache(*cache)
    for dest, a in done:
        write_atomic(a, dest)
    if failures:
        raise AnalysisIncomplete(done, failures)
    return done


def _analyze_each(runs, dests, from_folder, params):
    from .analysis import analyze

    done, failures = [], []
    import yaml

    for r, dest in zip(runs, dests):
        try:
            try:
                ds = _open_run(r)
                try:
                    done.append((dest, analyze(ds, params, name=str(r))))
                finally:
                    ds.close()
            except (BadPart, SpecError, yaml.YAMLError) as exc:  # a checkpoint read as it moves
                raise AnalysisError(f"the checkpoint of '{r}' changed while it was read ({exc}); "
                                    f"the run may have finished: analyze it again") from None
        except AnalysisError as exc:
            if r not in from_folder:  # a file named on the command line: nothing is written
                raise
            failures.append(f"{r}: {exc}" if str(r) not in str(exc) else str(exc))
    return done, failures


def summary_table(analyses) -> str:
    from .analysis import format_summary, summary_row

    return format_summary([summary_row(a) for a in analyses])


def plot_files(analysis_files, kind: str, output: Union[str, Path], *,
               dpi: Optional[float] = None, size=None) -> Path:
    """Draw plot ``kind`` of the analysis files into ``output`` (.png or .pdf), ``size``
    inches ("6.4x4.8" or (6.4, 4.8); default: the kind's own) at ``dpi`` (default 300)."""
    from .plots import check_dpi, parse_size, plot

    check_dpi(dpi)  # a bad dpi or size is told before any file is read
    if size is not None:
        parse_size(size)
    files = []
    for f in map(Path, analysis_files):  # an analyzed sweep folder stands for its analyses
        if f.is_dir():
            found = sorted(f.glob("*_analysis.nc"), key=natural_key)
            if not found:
                raise AnalysisError(f"folder '{f}' holds no analysis files (*_analysis.nc); "
                                    f"make them with granchain analyze {f}")
            files += found
        else:
            files.append(f)
    analyses = []
    for f in files:
        a = _open_run(Path(f), "analysis")
        if "beta" not in a or "log10_m2_mean" not in a:
            raise AnalysisError(f"'{f}' is not a granchain analysis file "
                                f"(make one with granchain analyze)")
        analyses.append(a)
    return plot(analyses, kind, output, dpi=dpi, size=size)
