#!/usr/bin/env python
"""One point of the models study (docs/MODELS.md): a kind of excitation and an amplitude, its
four runs (hertz, fput4, fput3, harmonic on the same chains), reduced to a small point file
that survives without the run files.

    python scripts/models_point.py plan [--points "KIND:AMP KIND:AMP ..."]
    python scripts/models_point.py write RESULTS KIND AMP --analysis A -o POINTS
                                   [--command CMD] [--bootstrap B]

``plan`` prints the points in the order to run them, one a line, ``KIND AMP NAME`` (AMP as
the point names write it, NAME the sweep point of configs/models/KIND_MODEL.yaml, for
``granchain run --point NAME``): the given ones, or by default where the models depart from
Hertz first (PRIORITY).  A point not on the grid is a one-line error (exit 2).

``write`` reads the four run files RESULTS/KIND_MODEL/NAME.nc, analyzes each into
A/KIND_MODEL/NAME_analysis.nc (not one where fewer realizations survived than a bootstrap
band needs, 4: then its point records the blow-ups alone), compares each model
with Hertz by analysis.compare_paired, and writes POINTS/KIND_u=AMP.json: per model its
realizations, blow-ups, beta(t_max) with its band, <P>*, the wall time and the realizations
computed of its run (the last "wrote ...: R realizations ... in S s" line of
RESULTS/KIND_MODEL/NAME.log, granchain run's own output), and for the three models the whole
compare_paired result against Hertz ("paired": Δβ at t_max and where centred, with their
paired bands, <P>* of both, their difference and its band, log10 Lambda where both runs have
it; null where too few realizations survived); then the spec's scale, the machine (the CPU
model of /proc/cpuinfo, the core count), the date, granchain's version and the command.
scripts/models_tables.py builds the tables from these files alone.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import re
import sys
from pathlib import Path

KINDS = ("displacement", "momentum")
MODELS = ("hertz", "fput4", "fput3", "harmonic")  # hertz first: the others pair with it
#: the default order: where the models depart from Hertz first (docs/MODELS.md), each
#: amplitude displacement then momentum
PRIORITY_AMPLITUDES = ("0.0215", "0.0464", "0.215", "0.464", "1", "0.1", "0.01", "2.15",
                       "4.64", "10")
PRIORITY = " ".join(f"{k}:{u}" for u in PRIORITY_AMPLITUDES for k in KINDS)
CONFIGS = Path(__file__).resolve().parent.parent / "configs" / "models"


class PointError(ValueError):
    """Bad input to this script: one line, exit 2."""


def grid(kind: str) -> dict:
    """{amplitude as the names write it: point name} of configs/models/KIND_hertz.yaml."""
    from granular_cli.sweep import format_value, load_plan

    plan = load_plan(CONFIGS / f"{kind}_hertz.yaml")
    return {format_value(pt.params["excitation.amplitude"]): pt.name for pt in plan.points}


def plan_points(points: str | None) -> list[tuple[str, str, str]]:
    """[(kind, amplitude, point name)] of a "KIND:AMP ..." list (default PRIORITY), each once,
    in the order given."""
    from granular_cli.sweep import format_value

    grids = {k: grid(k) for k in KINDS}
    out = []
    for item in (points if points is not None else PRIORITY).replace(",", " ").split():
        kind, sep, amp = item.partition(":")
        if kind not in KINDS or not sep:
            raise PointError(f"--points {item}: give KIND:AMPLITUDE with KIND one of "
                             f"{', '.join(KINDS)} (e.g. displacement:0.1)")
        try:
            u = format_value(float(amp))
        except ValueError:
            u = amp
        if u not in grids[kind]:
            raise PointError(f"--points {item}: {amp} is not an amplitude of the grid "
                             f"(u = {', '.join(grids[kind])})")
        if (kind, u, grids[kind][u]) not in out:
            out.append((kind, u, grids[kind][u]))
    if not out:
        raise PointError("--points: give at least one KIND:AMPLITUDE (e.g. displacement:0.1)")
    return out


_WROTE = re.compile(r"wrote \S+: (\d+) realizations?(?: \(([^)]*)\))? in ([0-9.]+) s")
#: the realizations a run took rather than computed: from its checkpoint, from its run file
_TAKEN = re.compile(r"(\d+) (?:from the checkpoint|reused from the run file)")


def wall_of(run: Path) -> dict:
    """{"wall_s", "computed"} of the run that wrote the file ``run``: its attributes
    compute_wall_time_s and realizations_computed; for a file from before them, the last
    "wrote" line of its log beside it (RUN with .log; None: neither says)."""
    import netCDF4

    try:
        with netCDF4.Dataset(run) as nc:
            if "compute_wall_time_s" in nc.ncattrs():
                return {"wall_s": float(nc.compute_wall_time_s),
                        "computed": int(nc.realizations_computed)}
    except OSError:
        pass
    found, log = None, run.with_suffix(".log")
    if log.exists():
        for m in _WROTE.finditer(log.read_text()):
            found = m
    if found is None:
        return {"wall_s": None, "computed": None}
    R, s = int(found.group(1)), float(found.group(3))
    resumed = sum(int(n) for n in _TAKEN.findall(found.group(2) or ""))
    return {"wall_s": s, "computed": R - resumed}


def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count()}


def _plain(v):
    """JSON-ready: tuples as lists, numpy scalars as floats, NaN as null."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, bool) or v is None or isinstance(v, (int, str)):
        return v
    v = float(v)
    return v if v == v else None


def model_entry(run: Path, analysis: Path, bootstrap: int) -> dict:
    """The run's own numbers: realizations, blow-ups, beta(t_max) and its band, <P>*; its
    analysis file written (not where every realization blew up, nor where too few survived
    for a bootstrap band: then the point file records the blow-ups alone)."""
    import numpy as np
    import xarray as xr

    from granular_cli.analysis import AnalysisParams
    from granular_cli.analysis.reduce import _not_blown_up
    from granular_cli.api import analyze_files

    with xr.open_dataset(run) as ds:
        R = int(ds.sizes["realization"])
        blown = int(np.isfinite(ds["blow_up_time"].values).sum()) if "blow_up_time" in ds else 0
        survivors = int(np.sum(_not_blown_up(ds)))  # what the analysis keeps
    entry = {"realizations": R, "blown_up": blown, "beta": None, "beta_ci": None,
             "pstar": None, "pstar_se": None, "analysis": None}
    params = AnalysisParams(n_bootstrap=bootstrap)
    if survivors < params.min_realizations_bootstrap:
        return entry
    analysis.parent.mkdir(parents=True, exist_ok=True)
    (_, a), = analyze_files([run], analysis, params)
    entry.update(beta=a.attrs["beta_last"],
                 beta_ci=[a.attrs["beta_last_ci_low"], a.attrs["beta_last_ci_high"]],
                 pstar=float(a["participation_star"]),
                 pstar_se=float(a["participation_star"].attrs.get("standard_error", np.nan)),
                 analysis=str(analysis))
    return entry


def paired(run: Path, hertz: Path, bootstrap: int) -> dict | None:
    """compare_paired(model, hertz); None where too few realizations survived in both."""
    import xarray as xr

    from granular_cli.analysis import AnalysisError, AnalysisParams, compare_paired

    with xr.open_dataset(run) as a, xr.open_dataset(hertz) as b:
        try:
            return compare_paired(a, b, AnalysisParams(n_bootstrap=bootstrap),
                                  names=(str(run), str(hertz)))
        except AnalysisError as exc:
            if "usable in both" not in str(exc):
                raise
            return None


def write_point(res: Path, kind: str, amp: str, analysis: Path, out: Path, command: str,
                bootstrap: int) -> Path:
    import yaml

    from granular_cli import __version__

    name = dict((u, n) for _, u, n in plan_points(f"{kind}:{amp}"))[amp]
    runs = {m: res / f"{kind}_{m}" / f"{name}.nc" for m in MODELS}
    missing = [str(f) for f in runs.values() if not f.exists()]
    if missing:
        raise PointError(f"{kind} u = {amp}: no run file {missing[0]} (the four runs must be "
                         f"complete)")
    import xarray as xr

    with xr.open_dataset(runs["hertz"]) as ds:
        s = yaml.safe_load(ds.attrs["spec"])
    models = {}
    for m, f in runs.items():
        models[m] = model_entry(f, analysis / f"{kind}_{m}" / f"{name}_analysis.nc", bootstrap)
        models[m].update(wall_of(f))
        if m != "hertz":
            models[m]["paired"] = paired(f, runs["hertz"], bootstrap)
    doc = {"kind": kind, "amplitude": float(amp), "point": name,
           "spec": {"N": s["chain"]["N"], "alpha": s["chain"]["alpha"],
                    "seed": s["ensemble"]["seed"], "realizations": s["ensemble"]["realizations"],
                    "t_max": s["integration"]["t_max"], "dt": s["integration"]["dt"],
                    "method": s["integration"]["method"]},
           "bootstrap": bootstrap, "models": models, "machine": machine(),
           "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
           "granchain": __version__, "command": command}
    out.mkdir(parents=True, exist_ok=True)
    dest = out / f"{kind}_u={amp}.json"
    tmp = dest.with_name(dest.name + ".tmp")
    tmp.write_text(json.dumps(_plain(doc), indent=1) + "\n")
    tmp.replace(dest)  # whole or absent: a later checkout skips the point
    return dest


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("plan")
    p.add_argument("--points", default=None)
    w = sub.add_parser("write")
    w.add_argument("results", type=Path)
    w.add_argument("kind", choices=KINDS)
    w.add_argument("amplitude")
    w.add_argument("--analysis", type=Path, required=True)
    w.add_argument("-o", "--output", type=Path, required=True)
    w.add_argument("--command", default="")
    w.add_argument("--bootstrap", type=int, default=200)
    args = ap.parse_args(argv)
    if args.cmd == "write" and args.bootstrap < 1:
        print(f"error: --bootstrap must be at least 1 (got {args.bootstrap}): a point file "
              f"holds bands", file=sys.stderr)
        return 2
    try:
        if args.cmd == "plan":
            for kind, u, name in plan_points(args.points):
                print(kind, u, name)
            return 0
        amp = plan_points(f"{args.kind}:{args.amplitude}")[0][1]
        dest = write_point(args.results, args.kind, amp, args.analysis, args.output,
                           args.command, args.bootstrap)
        print(f"wrote {dest}")
    except PointError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
