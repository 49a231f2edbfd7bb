"""The public Python API: everything the CLI does, callable from Python.

    import granular_cli as gc
    spec = gc.load_spec("configs/quickstart.yaml")
    result = gc.run(spec, output="results/quick.nc")
    ds = xarray.open_dataset(result.path)

Running is pipeline.py (re-exported here); this module reads what runs wrote: partial runs from
their checkpoints, analyses, plots.  numba (the kernels), xarray and statsmodels (analysis) load
on first use, so that ``granchain status`` answers at Python start-up speed.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Optional, Union

if TYPE_CHECKING:
    import xarray as xr

    from ..analysis import AnalysisParams

from ..ensemble.checkpoint import BadPart, Checkpoint
from .errors import AnalysisError
from ..ensemble.outcome import (Interrupted, RunFailure, RunResult, StorageFailure,  # noqa: F401
                                plural, shown, storage_failure)
from ..ensemble.pipeline import (RunOptions, point_status, prepare_output, run, run_plan,  # noqa: F401
                                 status)
from .spec import SpecError
from ..ensemble.store import PartsSource, build_dataset, chunk_cache, write_atomic
from ..ensemble.sweep import natural_key

__all__ = ["AnalysisIncomplete", "Interrupted", "RunFailure", "RunOptions", "RunResult",
           "StorageFailure", "analyze_files", "default_analysis_path", "load_partial",
           "plot_files", "plural", "point_status", "prepare_output", "run", "run_plan", "shown",
           "status", "storage_failure", "summary_table"]


def expand_folders(paths, pattern: str, what: str, hint: str = "") -> tuple[list, set]:
    """The files named, a folder standing for its files matching ``pattern`` (in numeric
    order, e.g. a sweep folder's run or analysis files): (files, those that came from a
    folder).  An empty folder is an AnalysisError naming ``what`` it should hold."""
    files, from_folder = [], set()
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted((f for f in p.glob(pattern) if pattern != "*.nc"
                            or not f.stem.endswith("_analysis")), key=natural_key)
            if not found:
                raise AnalysisError(f"folder '{p}' holds no {what}{hint.format(p)}")
            files += found
            from_folder.update(found)
        else:
            files.append(p)
    return files, from_folder


class AnalysisIncomplete(AnalysisError):
    """Some run files of a sweep folder could not be analyzed; the others were (``done``,
    as analyze_files returns it).  ``failures``: one line per file that was left out."""

    def __init__(self, done: list, failures: list[str]):
        self.done, self.failures = done, failures
        super().__init__(f"{len(failures)} of {len(done) + len(failures)} run file(s) not "
                         f"analyzed: {failures[-1]}")


def load_partial(path: Union[str, Path]) -> "xr.Dataset":
    """The run Dataset of the realizations finished so far, from the checkpoint beside
    ``path`` (attribute ``partial`` = 1, ``realizations_done``), read lazily (bounded memory);
    parts that fail their verification are left out.  Raises AnalysisError."""
    import yaml

    from .spec import spec_from_dict

    path = Path(path)
    probe = Checkpoint(path, "")
    hashes = probe.stored_hashes()
    try:
        spec_text = (probe.folder / "spec.yaml").read_text()
        h = hashes[0]
    except (OSError, IndexError):
        raise AnalysisError(f"run file '{path}' does not exist, nor a checkpoint of it") from None
    ran = spec_from_dict(yaml.safe_load(spec_text))
    ck = Checkpoint(path, h, discard_other_versions=True, accepted=hashes)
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
    beside each run).  All inputs are checked before anything is written.  Raises
    AnalysisError (one line) on bad input, StorageFailure where a file cannot be written.
    """
    try:
        return _analyze_files(runs, output, params)
    except OSError as exc:
        raise storage_failure(exc, output or "the analysis file") from None


def _analyze_files(runs, output, params):
    runs, from_folder = expand_folders(runs, "*.nc", "run files (*.nc)")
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
    from ..ensemble.files import folder_problem

    for dest in dests:  # before any work: a folder that cannot hold the analysis
        problem = folder_problem(dest)
        if problem:
            raise AnalysisError(f"{problem}; choose another -o")
    with chunk_cache():  # read in order, each chunk once: a small cache is enough
        done, failures = _analyze_each(runs, dests, from_folder, params)
    for dest, a in done:
        write_atomic(a, dest)
    if failures:
        raise AnalysisIncomplete(done, failures)
    return done


def _analyze_each(runs, dests, from_folder, params):
    from ..analysis import analyze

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
    from ..analysis import format_summary, summary_row

    return format_summary([summary_row(a) for a in analyses])


def plot_files(analysis_files, kind: str, output: Union[str, Path], *,
               dpi: Optional[float] = None, size=None) -> Path:
    """Draw plot ``kind`` of the analysis files into ``output`` (.png or .pdf), ``size``
    inches ("6.4x4.8" or (6.4, 4.8); default: the kind's own) at ``dpi`` (default 300)."""
    from ..plots import check_dpi, parse_size, plot

    check_dpi(dpi)  # a bad dpi or size is told before any file is read
    if size is not None:
        parse_size(size)
    files, _ = expand_folders(analysis_files, "*_analysis.nc",
                              "analysis files (*_analysis.nc)",
                              "; make them with granchain analyze {}")
    analyses = []
    for f in files:
        a = _open_run(Path(f), "analysis")
        modes_file = a.attrs.get("title") == "granchain modes analysis"  # granchain modes
        if a.attrs.get("title") == "granchain normal modes":  # the modes, not their analysis
            raise AnalysisError(f"'{f}' is a normal modes file, not an analysis file: plot its "
                                f"analysis, {Path(f).with_name(Path(f).stem + '_analysis.nc')} "
                                f"(granchain modes writes both)")
        if ("beta" not in a or "log10_m2_mean" not in a) and not modes_file:
            raise AnalysisError(f"'{f}' is not a granchain analysis file "
                                f"(make one with granchain analyze)")
        analyses.append(a)
    try:
        return plot(analyses, kind, output, dpi=dpi, size=size)
    except OSError as exc:
        raise storage_failure(exc, output) from None


def compare_files(a: Union[str, Path], b: Union[str, Path],
                  params: Optional["AnalysisParams"] = None) -> dict:
    """The paired comparison of two run files of the same chains (analysis.compare_paired:
    beta_a - beta_b at t_max and where the centred fits last apply, <P>*_a - <P>*_b, and
    log10 Lambda where both have tangent dynamics, each with its paired bootstrap band), plus
    ``names`` (the two file names).  AnalysisError (one line) for a file that is not a run file
    or two files of different chains, realizations or sample times."""
    import xarray as xr

    from ..analysis import compare_paired

    a, b = Path(a), Path(b)
    for f in (a, b):
        if not f.is_file():
            raise AnalysisError(f"run file '{f}' does not exist")
    try:
        da, db = xr.open_dataset(a), xr.open_dataset(b)
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"cannot read '{a}' or '{b}' as netCDF ({type(exc).__name__})") \
            from None
    with da, db:
        out = compare_paired(da, db, params, (a.name, b.name))
    out["names"] = (a.name, b.name)
    return out

