"""``granchain modes``: the normal modes of every realization of a spec, in a netCDF file
(docs/MODES.md).  The same chains a run integrates (initial.make_chain), parallel over the
realizations (a joblib pool, as ``run``), checkpointed part by part (checkpoint.Checkpoint: a
killed computation resumes where it stopped), the resources checked before any work, and the
file written atomically with the spec and its hash; then its analysis (analysis/modes.py).
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Union

import numpy as np

from .._version import __version__
from .identity import MODES_FORMAT, modes_hash  # noqa: F401 (MODES_FORMAT: its home was here)
from ..interface.spec import RunSpec, SpecError, load_spec

MODES_TITLE = "granchain normal modes"

#: name -> (dims, units, long_name) of the variables of a modes file
VARIABLES = {
    "frequency": (("realization", "mode"), "1",
                  "normal-mode frequency omega_k of the linearized chain, ascending, in units of "
                  "the normalized frequency omega_c (1/s: times 1/time_unit_s)"),
    "mode_participation": (("realization", "mode"), "1",
                           "participation number of the mode P_k = 1 / sum_n v_kn^4, in sites"),
    "mode_centre": (("realization", "mode"), "1",
                    "centre of the mode c_k = sum_n n v_kn^2, a bead index"),
    "localization_length": (("realization", "mode"), "1",
                            "localization length l_k = sqrt(2 sum_n (n - c_k)^2 v_kn^2) (the "
                            "decay length of an exponentially localized mode), in sites"),
    "radii": (("realization", "bead"), "1", "bead radius R_n / R (R = chain.radius_m)"),
    "mass": (("realization", "bead"), "1", "with chain.beads: bead mass m_n / m~ (inf at a "
                                           "fixed wall)"),
    "contact_A": (("realization", "chain_contact"), "1", "with chain.beads: Hertz constant "
                                                         "A'_n of contact n = 1..N+1"),
    "mode_shape": (("realization", "mode", "bead"), "1",
                   "orthonormal eigenvector v_kn of D = M^-1/2 L M^-1/2 (walls 0); the "
                   "displacement shape is v_kn / sqrt(m_n), m_n = (R_n / R~)^3"),
}
_STATS = ("frequency", "mode_participation", "mode_centre", "localization_length")


def default_modes_path(spec: RunSpec) -> Path:
    """Beside output.path, with ``_modes.nc`` for its suffix: results/run.nc ->
    results/run_modes.nc."""
    p = Path(spec.output.path)
    return p.with_name(p.stem + "_modes.nc")


def check_spectrum(spec: RunSpec) -> None:
    if not spec.linear_spectrum:
        from ..physics.modes import NO_SPECTRUM

        raise SpecError(f"modes: {NO_SPECTRUM}")


# -- the resource estimate ---------------------------------------------------------------------

@dataclass(frozen=True)
class ModesEstimate:
    worker_bytes: int
    main_bytes: int
    part_bytes: int  # one realization's part on disk
    n_jobs: int
    realizations: int

    @property
    def memory(self) -> int:
        return self.n_jobs * self.worker_bytes + self.main_bytes

    def lines(self) -> list[str]:
        from ..estimates.resources import _human

        return [f"memory: {_human(self.worker_bytes)} per worker x {self.n_jobs} + "
                f"{_human(self.main_bytes)} main = {_human(self.memory)}",
                f"disk: {_human(self.realizations * self.part_bytes)} of checkpoint parts "
                f"({_human(self.part_bytes)} per realization), as much again for the file"]


def modes_estimate(spec: RunSpec, n_jobs: int, shapes: bool) -> ModesEstimate:
    """Memory per worker: the process, the chain, one band of eigenvectors (modes.band_size,
    BAND_ARRAYS arrays of N x b), the statistics (and the shapes, N (N + 2) doubles) three times (kept,
    pickled, saved); the main process holds the statistics of every realization for the
    file."""
    from ..physics.modes import BAND_ARRAYS, band_size
    from ..estimates.resources import BASE_PROCESS, CHAIN_ARRAYS

    N, R = spec.chain.N, spec.ensemble.realizations
    part = 8 * (len(_STATS) * N + N + 2) + (8 * N * (N + 2) if shapes else 0)
    band = BAND_ARRAYS * 8 * N * band_size(N) + 8 * 8 * N  # a band's work + sterf's
    worker = BASE_PROCESS + CHAIN_ARRAYS * 8 * (N + 2) + band + 3 * part
    main = BASE_PROCESS + 2 * 8 * R * (len(_STATS) * N + N + 2) + 2 * part
    return ModesEstimate(worker, main, part, max(1, n_jobs), R)


def _check_resources(spec: RunSpec, path: Path, n_jobs: int, shapes: bool) -> None:
    from ..estimates.resources import _human, available_memory, free_disk

    e = modes_estimate(spec, n_jobs, shapes)
    mem = available_memory()
    if mem is not None and e.memory > mem:
        raise SpecError(f"resources: the modes need about {_human(e.memory)} of memory "
                        f"({n_jobs} worker(s) x {_human(e.worker_bytes)} + the main process) "
                        f"but {_human(mem)} is available; reduce chain.N"
                        + (", drop --shapes" if shapes else "")
                        + (", or use fewer -j workers" if n_jobs > 1 else ""))
    free = free_disk(path.parent)
    need = 2 * e.realizations * e.part_bytes
    if free is not None and need > free:
        raise SpecError(f"resources: the modes file and its parts need about {_human(need)} on "
                        f"'{path.parent}' but {_human(free)} is free; reduce chain.N or "
                        f"ensemble.realizations" + (", or drop --shapes" if shapes else ""))


# -- one realization ---------------------------------------------------------------------------

def modes_of_realization(spec: RunSpec, i: int, shapes: bool = False) -> dict:
    """The mode statistics of realization i (and its v_k over beads 0..N+1 if ``shapes``)."""
    from ..physics.initial import make_chain
    from ..physics.modes import mode_statistics

    chain = make_chain(spec, i)
    st = mode_statistics(chain, shapes=shapes)
    out = {"frequency": st.frequency, "mode_participation": st.participation,
           "mode_centre": st.centre, "localization_length": st.localization_length,
           "radii": chain.radii}
    if spec.chain.beads is not None:  # the chain rebuilt from the file alone
        with np.errstate(divide="ignore"):
            out["mass"] = 1.0 / chain.invm
        out["contact_A"] = chain.A[1:].copy()
    if shapes:
        out["mode_shape"] = st.shapes
    return out


def _task(spec: RunSpec, i: int, shapes: bool, stop_file: Optional[str] = None):
    """(i, its modes), or (i, None) once a stop was requested (the checkpoint's stop file)."""
    import os

    if stop_file is not None and os.path.exists(stop_file):
        return i, None
    return i, modes_of_realization(spec, i, shapes)


def _iter(spec: RunSpec, todo: list, n_jobs: int, shapes: bool,
          stop_file: Optional[str] = None):
    if n_jobs == 1:
        for i in todo:
            yield _task(spec, i, shapes, stop_file)
        return
    from joblib import Parallel, delayed

    yield from Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
        delayed(_task)(spec, i, shapes, stop_file) for i in todo)


# -- the file ----------------------------------------------------------------------------------

@dataclass
class ModesResult:
    path: Path
    status: str  # "written" | "skipped" (an existing modes file of the same chains)
    realizations: int
    wall_s: float
    resumed: int = 0
    analysis_path: Optional[Path] = None

    def summary(self) -> str:
        if self.status == "skipped":
            return f"{self.path}: already complete for these chains, nothing to do"
        resumed = f" ({self.resumed} from the checkpoint)" if self.resumed else ""
        an = f"; analysis {self.analysis_path}" if self.analysis_path else ""
        return (f"wrote {self.path}: normal modes of {self.realizations} realization(s)"
                f"{resumed} in {self.wall_s:.1f} s{an}")


def _read_attr(path: Path, name: str) -> Optional[str]:
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            v = getattr(nc, name, None)
    except Exception:
        return None
    return None if v is None else str(v)


def _dataset(spec: RunSpec, ckpt, R: int, shapes: bool, h: str):
    import xarray as xr

    from ..physics.chain import units
    from .store import PartsSource, _PartsVariable

    N = spec.chain.N
    src = PartsSource(ckpt, range(R))
    beads = ("mass", "contact_A") if spec.chain.beads is not None else ()
    cols = {k: [] for k in (*_STATS, "radii", *beads)}
    for i in range(R):
        got = ckpt.members(i, list(cols))
        for k in cols:
            cols[k].append(got[k])
    data = {k: (VARIABLES[k][0], np.stack(v), {"units": VARIABLES[k][1],
                                               "long_name": VARIABLES[k][2]})
            for k, v in cols.items()}
    if shapes:
        import dask.array as da

        arr = da.from_array(_PartsVariable(src, range(R), "mode_shape", (N, N + 2), np.float64),
                            chunks=(1, N, N + 2), asarray=False, lock=False, inline_array=True,
                            meta=np.empty((0, 0, 0)))
        data["mode_shape"] = (VARIABLES["mode_shape"][0], arr,
                              {"units": "1", "long_name": VARIABLES["mode_shape"][2]})
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    coords = {"realization": ("realization", np.arange(R), {
                  "standard_name": "realization", "long_name": "disorder realization index",
                  "units": "1"}),
              "mode": ("mode", np.arange(1, N + 1), {
                  "long_name": "normal mode index k (1..N, increasing frequency)", "units": "1"}),
              "bead": ("bead", np.arange(N + 2), {
                  "long_name": "bead index n (0 and N+1 are the walls)", "units": "1"}),
              **({"chain_contact": ("chain_contact", np.arange(1, N + 2), {
                  "long_name": "contact n, between beads n-1 and n", "units": "1"})}
                 if beads else {}),
              }
    attrs = {"Conventions": "CF-1.10", "title": MODES_TITLE, "source": f"granchain {__version__}",
             "granchain_version": __version__, "history": f"{now} granchain modes",
             "creation_time": now, "spec": spec.to_yaml(), "spec_hash": spec.physics_hash(),
             "modes_hash": h, "model": spec.model, "precompression": int(spec.chain.precompression),
             "alpha": spec.chain.spread, "N": N, "realizations_total": R,
             **({"beads": spec.chain.beads.kind} if beads else {}),
             "seed": spec.ensemble.seed, "shapes": int(shapes), **units(spec.chain).as_attrs()}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _prepare(spec: RunSpec, output, force: bool, shapes: bool) -> tuple[Path, str, bool]:
    path = Path(output) if output is not None else default_modes_path(spec)
    if path.is_dir():
        raise SpecError(f"output '{path}' is a folder; give a file name such as "
                        f"{path / 'run_modes.nc'}")
    h = modes_hash(spec, shapes)
    if path.exists() and not force:
        old = _read_attr(path, "modes_hash")
        if old == h:
            return path, h, True
        what = "a modes file of other chains (or shapes)" if old else "not a granchain modes file"
        raise SpecError(f"output '{path}' exists and is {what}; choose another -o PATH or "
                        f"pass --force to overwrite it")
    return path, h, False


def modes_of(spec: Union[RunSpec, str, Path], output: Optional[Union[str, Path]] = None,
             n_jobs: Optional[int] = -1, progress: bool = True, force: bool = False,
             shapes: bool = False, analyze: bool = True,
             warn: Optional[Callable[[str], None]] = None) -> ModesResult:
    """Compute the normal modes of every realization of ``spec`` and write the modes file
    (default: beside output.path, ``_modes.nc``; docs/MODES.md), then its analysis (the
    density of states, <P_k> and the localization length against frequency:
    analysis.modes.analyze_modes) as ``..._modes_analysis.nc`` (``analyze``).

    F = 0 is refused (SpecError, exit 2: no linear spectrum), and so is a computation whose
    memory or disk does not fit.  Finished realizations are kept beside the output: running
    again after a kill resumes.  ``shapes``: the eigenvectors too (N^2 doubles a realization).
    """
    import time

    from .backends import Progress, resolve_n_jobs
    from .checkpoint import Checkpoint, OutputLock, remove_stale_temps
    from .executor import execute
    from .outcome import Interrupted, storage_failure
    from .store import check_writable, write_atomic

    if not isinstance(spec, RunSpec):
        spec = load_spec(spec)
    check_spectrum(spec)
    R = spec.ensemble.realizations
    try:
        jobs = resolve_n_jobs(n_jobs, R)
    except ValueError as exc:
        raise SpecError(f"--n-jobs: {exc}") from None
    path, h, complete = _prepare(spec, output, force, shapes)
    if complete:
        res = ModesResult(path, "skipped", R, 0.0)
        if analyze and not analysis_path(path).exists():
            res.analysis_path = _analyze(path)
        return res
    from .files import folder_problem

    problem = folder_problem(path)  # before the disk estimate, which would read 0 B free there
    if problem:
        raise SpecError(f"{problem}; choose another -o PATH")
    _check_resources(spec, path, jobs, shapes)
    t0 = time.perf_counter()
    try:
        check_writable(path)
        with OutputLock(path):
            remove_stale_temps(path.parent, path.name)
            ckpt = Checkpoint(path, h, discard_other_versions=force)
            ckpt.open(force, spec.to_yaml())
            done = ckpt.scan() & set(range(R))
            for bad, why in ckpt.bad:
                (warn or print)(f"checkpoint file '{bad.name.split('.')[0]}.npz' of '{path}' "
                                f"is bad ({why}); recomputing it")
            resumed = len(done)
            todo = [i for i in range(R) if i not in done]
            stop_file = str(ckpt.folder / ckpt.STOP)
            stopped = "an interruption"
            try:
                with Progress(R, resumed, progress, "granchain modes",
                              "writing the modes file...") as bar:
                    saved, stopped = execute(lambda todo: _iter(
                        spec, todo, resolve_n_jobs(jobs, len(todo) or 1), shapes, stop_file),
                        todo, ckpt, bar=bar)
            except KeyboardInterrupt:  # a second SIGINT: what was saved is kept
                pass
            done |= ckpt.present() & set(range(R))
            if len(done) < R:
                raise Interrupted(f"stopped by {stopped or 'an interruption'} after "
                                  f"{len(done)} of {R} realizations (kept in {ckpt.folder}); "
                                  f"run the same command again to resume")
            ds = _dataset(spec, ckpt, R, shapes, h)
            write_atomic(ds, path)
            ckpt.remove()
    except OSError as exc:
        raise storage_failure(exc, path) from None
    result = ModesResult(path, "written", R, time.perf_counter() - t0, resumed)
    if analyze:
        result.analysis_path = _analyze(path)
    return result


def analysis_path(path: Path) -> Path:
    """The analysis of a modes file: RUN_modes.nc -> RUN_modes_analysis.nc."""
    return path.with_name(path.stem + "_analysis.nc")


def _analyze(path: Path) -> Path:
    """Write the analysis of the modes file ``path`` (analysis.modes.analyze_modes)."""
    import xarray as xr

    from ..analysis.modes import analyze_modes
    from .outcome import storage_failure
    from .store import write_atomic

    dest = analysis_path(path)
    with xr.open_dataset(path) as ds:
        a = analyze_modes(ds, name=str(path))
    try:
        write_atomic(a, dest)
    except OSError as exc:
        raise storage_failure(exc, dest) from None
    return dest
