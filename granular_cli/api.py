"""The public Python API: everything the CLI does, callable from Python.

    import granular_cli as gc
    spec = gc.load_spec("configs/quickstart.yaml")
    result = gc.run(spec, output="results/quick.nc")
    ds = xarray.open_dataset(result.path)
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Union

import numpy as np

from .analysis import AnalysisError, AnalysisParams, analyze, format_summary, summary_row
from .ensemble import EnergyToleranceError, resolve_dt, resolve_n_jobs, run_realizations
from .spec import RunSpec, SpecError, load_spec
from .store import build_dataset, check_writable, read_spec_hash, write_atomic


class RunFailure(RuntimeError):
    """The run stopped (e.g. --strict and an energy error over tolerance); one-line message."""

    exit_code = 3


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

    def summary(self) -> str:
        if self.status == "skipped":
            return f"{self.path}: already complete for this spec, nothing to do"
        s = (f"wrote {self.path}: {self.realizations} realizations in {self.wall_s:.1f} s, "
             f"dt {self.dt:g}{' (auto)' if self.dt_auto else ''}, "
             f"largest energy_error {self.max_energy_error:.2e}")
        if self.tolerance is not None:
            s += (f"; {len(self.exceeded)} realization(s) over energy_tolerance "
                  f"{self.tolerance:g}" + (f": {list(self.exceeded)[:10]}" if self.exceeded
                                           else ""))
        return s


def prepare_output(spec: RunSpec, output: Optional[Union[str, Path]] = None,
                   force: bool = False) -> tuple[Path, bool]:
    """Resolve and check the output path before any work.  Returns (path, already_complete).

    An existing file made from the same spec (same spec_hash) is complete; any other existing
    file is refused unless ``force``.  Raises SpecError with a one-line message.
    """
    path = Path(output if output is not None else spec.output.path)
    if path.exists() and not path.is_dir():
        h = read_spec_hash(path)
        if h == spec.physics_hash() and not force:
            return path, True
        if not force:
            what = "a run of a different spec" if h else "not a granchain run file"
            raise SpecError(f"output '{path}' exists and is {what}; "
                            f"choose another -o PATH or pass --force to overwrite it")
    try:
        check_writable(path)
    except OSError as exc:
        raise SpecError(f"output folder '{path.parent}' is not writable "
                        f"({exc.strerror or exc}); choose another -o PATH") from None
    return path, False


def run(spec: Union[RunSpec, str, Path], output: Optional[Union[str, Path]] = None,
        n_jobs: Optional[int] = -1, progress: bool = True, force: bool = False,
        strict: bool = False) -> RunResult:
    """Run the ensemble of ``spec`` (a RunSpec or a YAML path) and write its netCDF file.

    ``strict``: with integration.energy_tolerance, stop at the first realization over it
    (RunFailure, nothing written); otherwise such realizations are flagged in the output.
    """
    if not isinstance(spec, RunSpec):
        spec = load_spec(spec)
    try:
        resolve_n_jobs(n_jobs, 1)
    except ValueError as exc:
        raise SpecError(f"--n-jobs: {exc}") from None
    path, complete = prepare_output(spec, output, force)
    if complete:
        return RunResult(path, "skipped", spec.ensemble.realizations, 0.0, float("nan"))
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
    try:
        results = run_realizations(ran, n_jobs=n_jobs, progress=progress, strict=strict)
    except EnergyToleranceError as exc:
        raise RunFailure(str(exc)) from None
    ds = build_dataset(ran, results, source_spec=spec, extra_attrs=extra)
    write_atomic(ds, path)
    tol = ran.integration.energy_tolerance
    exceeded = tuple(int(i) for i in ds["realization"].values[
        ds["energy_tolerance_exceeded"].values.astype(bool)]) if tol is not None else ()
    return RunResult(path, "written", len(results), time.perf_counter() - t0,
                     float(np.max(ds["energy_error"].values)), ran.integration.dt,
                     choice is not None, exceeded, tol)


def _open_run(path: Path, kind: str = "run") -> "xr.Dataset":
    import xarray as xr

    if not path.is_file():
        raise AnalysisError(f"{kind} file '{path}' does not exist")
    try:
        return xr.load_dataset(path)
    except Exception as exc:
        raise AnalysisError(f"'{path}' is not a netCDF file ({type(exc).__name__})") from None


def default_analysis_path(run_path: Union[str, Path]) -> Path:
    p = Path(run_path)
    return p.with_name(p.stem + "_analysis.nc")


def analyze_files(runs, output: Optional[Union[str, Path]] = None,
                  params: Optional[AnalysisParams] = None) -> list[tuple[Path, "xr.Dataset"]]:
    """Analyze run files; write one analysis file per run.  Returns [(path, analysis)].

    One run: ``output`` is the analysis file (default RUN_analysis.nc beside the run).  Several
    runs: ``output`` is a folder (default: beside each run).  All inputs are checked before
    anything is written.  Raises AnalysisError (one line) on bad input.
    """
    runs = [Path(r) for r in runs]
    if not runs:
        raise AnalysisError("give at least one run file")
    if output is not None and len(runs) > 1 and Path(output).suffix == ".nc":
        raise AnalysisError("with several run files, -o must name a folder, not a .nc file")
    done = []
    for r in runs:
        done.append((r, analyze(_open_run(r), params, name=str(r))))
    out = []
    for r, a in done:
        if output is None:
            dest = default_analysis_path(r)
        elif len(runs) == 1 and Path(output).suffix == ".nc":
            dest = Path(output)
        else:
            dest = Path(output) / default_analysis_path(r).name
        if dest.resolve() == r.resolve():
            raise AnalysisError(f"analysis output '{dest}' would overwrite its run file")
        write_atomic(a, dest)
        out.append((dest, a))
    return out


def summary_table(analyses) -> str:
    return format_summary([summary_row(a) for a in analyses])


def plot_files(analysis_files, kind: str, output: Union[str, Path]) -> Path:
    """Draw plot ``kind`` of the analysis files into ``output`` (.png or .pdf)."""
    from .plots import plot

    analyses = []
    for f in analysis_files:
        a = _open_run(Path(f), "analysis")
        if "beta" not in a or "log10_m2_mean" not in a:
            raise AnalysisError(f"'{f}' is not a granchain analysis file "
                                f"(make one with granchain analyze)")
        analyses.append(a)
    return plot(analyses, kind, output)
