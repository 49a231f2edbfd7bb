#!/usr/bin/env python
"""Markdown tables of the open questions (docs/OPEN.md), read from the analysis files of
scripts/reproduce_open.sh.

    python scripts/open_tables.py [ANALYSIS_DIR [WALL_TIMES]]   # default docs/open/analysis

One row per analysis file (a run, or a point of a sweep folder), with:
  R          realizations used (of the total; "of" marks a partial ensemble from a checkpoint)
  N, t_max, method dt (retries: how many realizations kept a halved dt)
  beta       beta at t_max with its 95% bootstrap band (one-sided: trails a changing beta),
             and beta_c where the centred LOWESS window and stencil last apply, at t_c
  beta = 1   where the centred beta (and its band's low and high edges) last cross 1 from
             below, if they do (">" the last centred time: not yet; "–" never below 1 after 10^2)
  <P>*       <P> over t_max/2 .. t_max with its standard error
  gaps       (runs that watched gaps) realizations with contact n0 open at t = 0, with a contact
             |n - n0| <= 4 ever open, with any observed contact ever open
  max err    the largest |dE/E| of any realization
The heading of each table gives the wall time of the config's `granchain run` invocations
(WALL_TIMES lines "config: N s", summed: a resumed run counts every invocation).

Then, from the amplitude map (question 4: the q4_map_* sweeps), one table of both kinds at
each amplitude and where each regime boundary lies by these rules (`boundaries`):
  beta leaves the linear limit   the smallest amplitude whose beta(t_max) band is disjoint
                                 from the band of the kind's smallest amplitude
  <P>* leaves the linear limit   the smallest amplitude whose <P>* differs from the smallest
                                 amplitude's by more than 2 combined standard errors
  the kinds meet (beta)          the smallest amplitude measured for both kinds from which on
                                 (at it and every larger one measured for both) their beta
                                 bands overlap (the table also gives the range of
                                 the amplitudes this looks at: one measured later above
                                 them can still move it)
each given as "between the amplitude before and this one".
"""

from __future__ import annotations

import re
import sys
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import numpy as np
import xarray as xr

from granular_cli.analysis import centred_index


def crossing(t: np.ndarray, y: np.ndarray, level: float = 1.0) -> str:
    """Where y (on the centred part of the grid, t >= 1e2) last crosses level from below."""
    ok = t >= 100
    t, y = t[ok], y[ok]
    if not y.size:
        return "–"
    if y[-1] < level:
        return f"> {t[-1]:.3g}"
    below = np.flatnonzero(y < level)
    if not below.size:
        return "–"
    k = below[-1]  # y[k] < level <= y[k+1]: interpolate in log t
    lt = np.log10(t[k]) + (level - y[k]) / (y[k + 1] - y[k]) * (np.log10(t[k + 1]) -
                                                              np.log10(t[k]))
    return f"{10 ** lt:.3g}"


def wall_times(path: Path | None) -> dict:
    total = defaultdict(int)
    if path is not None and path.exists():
        for line in path.read_text().splitlines():
            m = re.match(r"(\S+): (\d+) s", line)
            if m:
                total[m.group(1)] += int(m.group(2))
    return total


def is_partial(a: xr.Dataset) -> bool:
    """An analysis of a run in progress (from its checkpoint): fewer realizations than asked."""
    return (int(a.attrs["realizations_used"]) < int(a.attrs["realizations_total"])
            or bool(int(a.attrs.get("partial", 0))))


def row(name: str, a: xr.Dataset) -> list[str]:
    used, total = int(a.attrs["realizations_used"]), int(a.attrs["realizations_total"])
    R = f"{used} of {total}" if is_partial(a) else f"{used}"
    dt = float(a.attrs["dt"])
    retried = int((a["dt_used"].values < dt).sum()) if "dt_used" in a else 0
    method = f"{a.attrs['method']} {dt:g}" + (f" ({retried} retried)" if retried else "")
    band = (f" [{a.attrs['beta_last_ci_low']:.2f}, {a.attrs['beta_last_ci_high']:.2f}]"
            if "beta_last_ci_low" in a.attrs else "")
    bt, b = a["beta_time"].values, a["beta"].values
    kc = centred_index(b.size, int(a.attrs.get("beta_end_points", 0)))
    band_c = (f" [{a['beta_ci_low'].values[kc]:.2f}, {a['beta_ci_high'].values[kc]:.2f}]"
              if "beta_ci_low" in a else "")
    beta = (f"{a.attrs['beta_last']:.2f}{band}; β_c {b[kc]:.2f}{band_c} at {bt[kc]:.3g}")
    cross = crossing(bt[:kc + 1], b[:kc + 1])
    if "beta_ci_low" in a:
        cross += (f" [{crossing(bt[:kc + 1], a['beta_ci_high'].values[:kc + 1])}, "
                  f"{crossing(bt[:kc + 1], a['beta_ci_low'].values[:kc + 1])}]")
    ps = a["participation_star"]
    se = ps.attrs.get("standard_error", float("nan"))
    pstar = f"{float(ps):.1f} ± {se:.1f}" if np.isfinite(se) else f"{float(ps):.1f}"
    if "gap_ever_near" in a.attrs:
        c = (lambda k: f"{round(a.attrs[k] * used)}" if k in a.attrs else "–")
        gaps = f"{c('gap_open_t0_n0')} / {c('gap_ever_near')} / {c('gap_ever_any')}"
    else:
        gaps = "–"
    err = a["energy_error_max"].values
    return [name, R, f"{int(a.attrs['N'])}", f"{float(a.attrs['t_max']):g}", method, beta,
            cross, pstar, gaps, f"{np.nanmax(err):.1e}"]


HEAD = ["run", "R", "N", "t_max", "method dt", "β(t_max) [95%]; β_c [95%] at t_c",
        "β_c = 1 at t [band]", "⟨P⟩*", "gaps: t = 0 / ever near / ever", "max \\|ΔE/E\\|"]


class MapPoint(NamedTuple):
    """One point of the amplitude map: beta(t_max) with its 95% band, <P>* with its error."""
    kind: str
    amplitude: float
    beta: float
    low: float
    high: float
    pstar: float
    se: float
    partial: bool = False  # from a checkpoint: fewer realizations than the spec's


def _between(amps: list[float], k: int | None) -> str:
    if k is None:
        return f"not up to {amps[-1]:g}" if amps else "–"
    return f"{amps[k - 1]:g} – {amps[k]:g}" if k > 0 else f"≤ {amps[0]:g}"


def _has_band(p: MapPoint) -> bool:
    return bool(np.isfinite(p.low) and np.isfinite(p.high))


def boundaries(points: list[MapPoint]) -> dict[str, str]:
    """The regime boundaries of the map by the rules of the module docstring.  A point without
    a band (or without a standard error) cannot decide a rule and is left out of it; when the
    smallest amplitude has none the rule is "undetermined"."""
    out = {}
    kinds = sorted({p.kind for p in points})
    for kind in kinds:
        ps = sorted((p for p in points if p.kind == kind), key=lambda p: p.amplitude)
        for name, ok, leaves in (
                ("β", _has_band,
                 lambda p, r: p.low > r.high or p.high < r.low),
                ("⟨P⟩*", lambda p: np.isfinite(p.pstar) and np.isfinite(p.se),
                 lambda p, r: abs(p.pstar - r.pstar) > 2 * np.hypot(p.se, r.se))):
            use = [p for p in ps if ok(p)]
            if not use or use[0] is not ps[0]:
                out[f"{kind}: {name} leaves the linear limit"] = "undetermined"
                continue
            k = next((k for k, p in enumerate(use) if leaves(p, use[0])), None)
            out[f"{kind}: {name} leaves the linear limit"] = _between(
                [p.amplitude for p in use], k)
    if len(kinds) == 2:
        a, b = ({p.amplitude: p for p in points if p.kind == kind and _has_band(p)}
                for kind in kinds)
        common = sorted(set(a) & set(b))
        overlap = [a[x].low <= b[x].high and b[x].low <= a[x].high for x in common]
        k = len(overlap)
        while k > 0 and overlap[k - 1]:
            k -= 1
        out["the kinds meet (β bands overlap from)"] = (
            "–" if not common else _between(common, k if k < len(common) else None))
        # the meet rule looks only at these: a larger amplitude measured later can move it
        out["both kinds measured (with a band) at"] = (
            "–" if not common else f"{common[0]:g} – {common[-1]:g} ({len(common)} amplitudes)")
    return out


def map_points(files: list[Path]) -> list[MapPoint]:
    points = []
    for f in files:
        with xr.open_dataset(f) as a:
            ps = a["participation_star"]
            points.append(MapPoint(str(a.attrs["excitation"]), float(a.attrs["amplitude"]),
                                   float(a.attrs["beta_last"]),
                                   float(a.attrs.get("beta_last_ci_low", np.nan)),
                                   float(a.attrs.get("beta_last_ci_high", np.nan)), float(ps),
                                   float(ps.attrs.get("standard_error", np.nan)),
                                   is_partial(a)))
    return points


def map_table(points: list[MapPoint]) -> str:
    """Markdown: both kinds at each amplitude, then the boundaries."""
    by = defaultdict(dict)
    for p in points:
        by[p.amplitude][p.kind] = p
    cell = (lambda p: (f"{p.beta:.2f} [{p.low:.2f}, {p.high:.2f}]" + "*" * p.partial,
                       f"{p.pstar:.1f} ± {p.se:.1f}" + "*" * p.partial) if p else ("–", "–"))
    lines = ["| amplitude | β displacement | β momentum | ⟨P⟩* displacement | ⟨P⟩* momentum |",
             "|---|---|---|---|---|"]
    for amp in sorted(by):
        (bd, pd), (bm, pm) = cell(by[amp].get("displacement")), cell(by[amp].get("momentum"))
        lines.append(f"| {amp:g} | {bd} | {bm} | {pd} | {pm} |")
    if any(p.partial for p in points):
        lines += ["", "\\* a partial ensemble (a run in progress, from its checkpoint)"]
    lines += ["", "| boundary | amplitude |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in boundaries(points).items()]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    root = Path(argv[1]) if len(argv) > 1 else Path("docs/open/analysis")
    walls = wall_times(Path(argv[2]) if len(argv) > 2 else root.parent / "wall_times.txt")
    files = sorted(root.glob("*_analysis.nc")) + sorted(root.glob("*/*_analysis.nc"))
    if not files:
        print(f"open_tables: no analysis files under {root} (run scripts/reproduce_open.sh)",
              file=sys.stderr)
        return 2
    groups = defaultdict(list)
    for f in files:
        groups[f.parent.name if f.parent != root else f.name.split("_analysis")[0]].append(f)
    for g, fs in groups.items():
        w = walls.get(g)
        wall = (f" (wall time of its runs: {w / 60:.0f} min)" if w >= 120 else
                f" (wall time of its runs: {w} s)") if w else ""
        print(f"### {g}{wall}\n\n| " + " | ".join(HEAD) + " |\n|" + "---|" * len(HEAD))
        rows = []
        for f in fs:
            with xr.open_dataset(f) as a:
                rows.append((float(a.attrs.get("amplitude", 0)),
                             row(f.name.replace("_analysis.nc", ""), a)))
        for _, r in sorted(rows, key=lambda x: x[0]):
            print("| " + " | ".join(r) + " |")
        print()
    q4 = [f for f in files if f.parent.name.startswith("q4_map_")]
    if q4:
        print("### q4: the amplitude map, β(t_max) [95%] and ⟨P⟩*\n")
        print(map_table(map_points(q4)) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
