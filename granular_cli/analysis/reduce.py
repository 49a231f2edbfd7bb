"""The analysis driver: the checks of a run Dataset, the usable realizations, and ``analyze``
(one run Dataset -> its analysis Dataset: the reducers of the observables, one function
each)."""

from __future__ import annotations

import datetime as _dt
from typing import Optional

import numpy as np
import xarray as xr

from .._version import __version__
from ..interface.errors import AnalysisError
from ..interface.names import DEFAULT_POINTS_PER_DECADE
from .context import AnalysisParams, Reduction
from .summary import run_label

REQUIRED_RUN_VARIABLES = ("m2", "participation", "center_energy", "energy_error")


def check_run(ds: xr.Dataset, name: str = "run", verb: str = "analyze") -> None:
    """AnalysisError (one line) unless ``ds`` is a granchain run with realizations and at least
    3 sample times; an analysis or modes file is named as what it is, with the file to
    ``verb`` instead (analyze, compare) or the plot that draws it."""
    missing = [v for v in REQUIRED_RUN_VARIABLES if v not in ds]
    title = str(ds.attrs.get("title", ""))
    source = ds.attrs.get("source_run")
    if missing and title == "granchain analysis":
        made = f": {verb} the run file it was made from, {source}" if source else ""
        raise AnalysisError(f"{name} is an analysis file, not a run file{made}")
    if missing and title == "granchain modes analysis":
        made = f" of the normal modes file {source}" if source else " of a normal modes file"
        raise AnalysisError(f"{name} is the analysis{made} (granchain modes), not a run file: "
                            f"granchain plot -k spectrum draws it (and -k transmission beside "
                            f"the driven runs); {verb} a run file of granchain run")
    if missing and title == "granchain normal modes":
        raise AnalysisError(f"{name} is a normal modes file (granchain modes), not a run file: "
                            f"its analysis, drawn by granchain plot -k spectrum, is "
                            f"{_modes_analysis_name(name)}; {verb} a run file of granchain run")
    if "spec" not in ds.attrs or missing:
        what = f"missing variables {', '.join(missing)}" if missing else "no 'spec' attribute"
        raise AnalysisError(f"{name} is not a granchain run file ({what})")
    if ds.sizes.get("realization", 0) < 1 or ds.sizes.get("time", 0) < 3:
        raise AnalysisError(f"{name} has no realizations or fewer than 3 sample times")


def _modes_analysis_name(name: str) -> str:
    """RUN_modes.nc -> RUN_modes_analysis.nc, the name granchain modes gives the analysis."""
    return name[:-3] + "_analysis.nc" if name.endswith(".nc") else name + "_analysis.nc"


def _not_blown_up(ds: xr.Dataset) -> np.ndarray:
    """Mask of the realizations whose m2 is finite throughout and that did not blow up."""
    ok = np.all(np.isfinite(ds["m2"].values), axis=1)
    if "blow_up_time" in ds:
        ok &= ~np.isfinite(ds["blow_up_time"].values)
    return ok


def _usable(ds: xr.Dataset, p: AnalysisParams, name: str) -> tuple[xr.Dataset, list]:
    """The realizations that did not blow up (lazily selected), and those excluded."""
    ok = _not_blown_up(ds)
    excluded = [int(i) for i in ds["realization"].values[~ok]]
    if not ok.any():
        raise AnalysisError(f"{name}: every realization blew up; nothing to analyze")
    ds = ds.isel(realization=np.flatnonzero(ok))
    R = ds.sizes["realization"]
    if p.n_bootstrap > 0 and R < p.min_realizations_bootstrap:
        raise AnalysisError(f"{name} has {R} realization(s); a bootstrap band needs at least "
                            f"{p.min_realizations_bootstrap} (or use --bootstrap 0)")
    return ds, excluded


def _provenance(run_attrs: dict, name: str) -> dict:
    """creation_time of the analysis (ISO 8601, UTC, seconds: as the store writes a run's) and
    its CF history: the run's own lines, then one for this analysis."""
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    line = f"{now} granchain {__version__} analyze {name}"
    before = str(run_attrs.get("history", "")).rstrip("\n")
    return {"creation_time": now, "history": f"{before}\n{line}" if before else line}


def analyze(ds: xr.Dataset, params: Optional[AnalysisParams] = None,
            name: str = "run") -> xr.Dataset:
    """Derive beta, <P>, <P>*, <h_n0>, profiles, gap maps and fronts from one run Dataset:
    the reducers of the observables (observe.ROWS: ``row.reducers``, functions of this
    package), each Reduction -> (variables, coordinates, attributes)."""
    import yaml

    from ..observe import ROWS

    p = params or AnalysisParams()
    check_run(ds, name)
    ds, excluded = _usable(ds, p, name)
    spec = yaml.safe_load(ds.attrs["spec"])
    ctx = Reduction(ds, p, name, int(spec.get("output", {}).get("points_per_decade", DEFAULT_POINTS_PER_DECADE)),
                    int(ds.attrs.get("n0", spec["chain"]["N"] // 2)),
                    ds["time"].values.astype(np.float64), ds.sizes["realization"])
    out, coords, attrs = {}, {}, {}
    for row in ROWS:
        for fn in row.reducers:
            o, c, a = fn(ctx)
            out.update(o)
            coords.update(c)
            attrs.update(a)
    meta = dict(ds.attrs)
    meta.update(_provenance(ds.attrs, name))  # the run's creation_time and history replaced
    meta.update({
        "title": "granchain analysis",
        "source_run": name,
        "label": run_label(ds.attrs),
        "realizations_used": ctx.R,
        "realizations_excluded": ", ".join(map(str, excluded)) or "none",
    })
    meta.update(attrs)
    return xr.Dataset(out, coords=coords, attrs=meta)
