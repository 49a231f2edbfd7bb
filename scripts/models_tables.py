#!/usr/bin/env python
"""The trade between models, as tables (docs/MODELS.md), from the point files alone.

    python scripts/models_tables.py POINTS_FOLDER > tables.md

POINTS_FOLDER holds the point files KIND_u=AMP.json that scripts/models_point.py writes (one
per kind of excitation and amplitude, committed: no run file is needed here).  For each point
and model: β(t_max) with its band, Δβ = β_model − β_hertz at t_max with its 95% paired
bootstrap band, ⟨P⟩* and Δ⟨P⟩*/⟨P⟩*_hertz with its band, Δ log10 Λ where both runs had
tangent dynamics, the realizations paired and blown up, the wall time and the speed-up (Hertz's
seconds per computed realization over the model's: a run resumed from its checkpoint counts
only what it computed).  A model *agrees* with Hertz at a point, at a tolerance (tol_β,
tol_P), when both paired bands lie inside [−tol, +tol]: the difference is smaller than the
tolerance with 95% confidence; a model with a blown-up realization does not agree.  Then, per
kind and tolerance, the amplitude from which each model departs (the first of the points done
from which it never agrees again), the decision table (the cheapest model that agrees:
harmonic, fput3, fput4, hertz) and where it differs from the table `granchain status` prints
(granular_cli/estimates/advice.py), and the machines and dates of the points.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from granular_cli.advice import CHEAPEST_FIRST, TOLERANCES, models_at

KINDS = ("displacement", "momentum")
MODELS = ("fput4", "fput3", "harmonic")  # compared with hertz


def load_points(folder: Path) -> list[dict]:
    """The point files of a folder, by kind then amplitude."""
    points = [json.loads(f.read_text()) for f in sorted(Path(folder).glob("*_u=*.json"))]
    return sorted(points, key=lambda p: (KINDS.index(p["kind"]), p["amplitude"]))


def within(band, tol: float) -> bool:
    return band is not None and -tol <= band[0] and band[1] <= tol


def pstar_rel(c: dict) -> tuple[float, list]:
    """Δ⟨P⟩*/⟨P⟩*_hertz and its band, from compare_paired's difference (a = model, b = hertz)."""
    b = c["pstar_b"]
    return c["pstar_diff"] / b, [c["pstar_diff_ci"][0] / b, c["pstar_diff_ci"][1] / b]


def agrees(entry: dict, tol: tuple) -> bool:
    """Both paired bands of a model's entry inside the tolerance; no realization blown up."""
    c = entry.get("paired")
    if c is None or entry.get("blown_up"):
        return False
    return within(c["diff_last_ci"], tol[0]) and within(pstar_rel(c)[1], tol[1])


def cheapest(point: dict, tol: tuple) -> str:
    """The cheapest model that agrees with Hertz at the point (hertz itself if none)."""
    models = point["models"]
    return next(m for m in CHEAPEST_FIRST
                if m == "hertz" or (m in models and agrees(models[m], tol)))


def speedup(point: dict, model: str):
    """Hertz's seconds per computed realization over the model's (None: not measured)."""
    def rate(e):
        if not e.get("wall_s") or not e.get("computed"):
            return None
        return e["wall_s"] / e["computed"]

    h, m = rate(point["models"]["hertz"]), rate(point["models"][model])
    return h / m if h and m else None


def departs(rows: list):
    """The first amplitude from which a model never agrees again (None: it always agrees);
    rows: [(u, agrees)] in increasing u."""
    for k, (u, _) in enumerate(rows):
        if all(not ok for _, ok in rows[k:]):
            return u
    return None


def _band(v, band, fmt="+.3f") -> str:
    if v is None:
        return "–"
    return f"{v:{fmt}} [{band[0]:{fmt}}, {band[1]:{fmt}}]" if band else f"{v:{fmt}}"


def _marks(entry: dict) -> list[str]:
    return ["✓" if agrees(entry, tol) else "✗" for tol in TOLERANCES]


def point_rows(point: dict) -> list[str]:
    """The table rows of one point: Hertz's, then each model's against it."""
    u, h = point["amplitude"], point["models"]["hertz"]
    wall = f"{h['wall_s']:.1f}" if h.get("wall_s") is not None else "–"
    rows = [f"| {u:g} | hertz | {_band(h['beta'], h['beta_ci'], '.3f')} | – | "
            f"{_num(h['pstar'], '.2f')} | – | – | {h['realizations']} | {h['blown_up']} | "
            f"{wall} | 1 | – | – |"]
    for m in MODELS:
        e = point["models"].get(m)
        if e is None:
            continue
        c = e.get("paired")
        s = speedup(point, m) if e["beta"] is not None else None  # ran away: its time is no cost
        cells = [f"{u:g}", m, _band(e["beta"], e["beta_ci"], ".3f")]
        if c is None:
            cells += ["–", _num(e["pstar"], ".2f"), "–", "–", "0"]
        else:
            rel, rel_ci = pstar_rel(c)
            lyap = (_band(c["log10_lyapunov_diff"], c["log10_lyapunov_diff_ci"])
                    if c.get("log10_lyapunov_diff") is not None else "–")
            cells += [_band(c["diff_last"], c["diff_last_ci"]), _num(c["pstar_a"], ".2f"),
                      _band(rel, rel_ci), lyap, str(c["realizations"])]
        resumed = any((x.get("computed") or 0) < x["realizations"] for x in (h, e))
        cells += [str(e["blown_up"]), f"{e['wall_s']:.1f}" if e.get("wall_s") is not None
                  else "–", (f"{s:.2f}×" + (" (resumed)" if resumed else "")) if s else "–",
                  *_marks(e)]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def _num(v, fmt) -> str:
    return "–" if v is None else f"{v:{fmt}}"


HEAD = ("| u | model | β(t_max) [band] | Δβ [paired band] | ⟨P⟩* | Δ⟨P⟩*/⟨P⟩* [paired band] | "
        "Δ log10 Λ [band] | paired | blew up | wall (s) | speed-up | "
        + " | ".join(f"{b:g} / {p:.0%}" for b, p in TOLERANCES) + " |")


def kind_section(kind: str, points: list[dict]) -> list[str]:
    out = [f"## {kind}", "", HEAD, "|" + "---|" * HEAD.count(" | ") + "---|"]
    for p in points:
        out += point_rows(p)
    out.append("")
    for tol in TOLERANCES:
        gone = {m: departs([(p["amplitude"], agrees(p["models"][m], tol)) for p in points
                            if m in p["models"]]) for m in MODELS}
        out.append(f"Departs from Hertz ({kind}, {tol[0]:g} / {tol[1]:.0%}): " + "; ".join(
            f"{m} from u = {u:g}" if u is not None else f"{m}: agrees at every point done"
            for m, u in gone.items()) + "  ")
    return out + [""]


def decision_section(points: list[dict]) -> list[str]:
    """Per tolerance: the cheapest model that agrees, kinds against the amplitudes done, and
    where the advice of granular_cli/estimates/advice.py says otherwise."""
    us = sorted({p["amplitude"] for p in points})
    out = []
    for i, tol in enumerate(TOLERANCES):
        out += [f"## The cheapest model that agrees with Hertz: |Δβ| ≤ {tol[0]:g}, "
                f"|Δ⟨P⟩*|/⟨P⟩* ≤ {tol[1]:.0%}", "",
                "| kind | " + " | ".join(f"u = {u:g}" for u in us) + " |",
                "|---|" + "---|" * len(us)]
        differ = []
        for kind in KINDS:
            got = {p["amplitude"]: cheapest(p, tol) for p in points if p["kind"] == kind}
            if not got:
                continue
            out.append(f"| {kind} | " + " | ".join(got.get(u, "–") for u in us) + " |")
            differ += [f"{kind} u = {u:g}: {m} (advice: {models_at(kind, u)[i]})"
                       for u, m in got.items() if models_at(kind, u)[i] != m]
        out += ["", "Where granular_cli/estimates/advice.py (what `granchain status` says) differs: "
                + ("; ".join(differ) if differ else "nowhere") + ".", ""]
    return out


def render(points: list[dict], source: str) -> str:
    out = ["# Models against Hertz, paired on the same chains", ""]
    if not points:
        return "\n".join(out + [f"No point done yet (no point file in {source}).", ""])
    sc = points[0]["spec"]
    out += [f"From `python scripts/models_tables.py {source}`: {len(points)} point file(s) "
            f"(N = {sc['N']:g}, t_max = {sc['t_max']:g}, {sc['realizations']} realizations, "
            f"{points[0]['bootstrap']} bootstrap resamples).  Δβ = β_model − β_hertz at "
            "t_max; Δ⟨P⟩* relative to Hertz's; a mark per tolerance (|Δβ|, |Δ⟨P⟩*|/⟨P⟩*): ✓ "
            "both paired bands inside it, ✗ not (or a realization blew up).  Speed-up: "
            "Hertz's seconds per computed realization over the model's, on the same "
            "machine ('resumed': a run went on from its checkpoint, only what it computed "
            "counts; none where too few realizations survived for a band).", ""]
    for kind in KINDS:
        mine = [p for p in points if p["kind"] == kind]
        if mine:
            out += kind_section(kind, mine)
    out += decision_section(points)
    out += ["## The points", "", "| kind | u | date | machine | command |", "|---|---|---|---|---|"]
    out += [f"| {p['kind']} | {p['amplitude']:g} | {p['date']} | {p['machine']['cpu']}, "
            f"{p['machine']['cores']} cores | `{p['command']}` |" for p in points]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("points", type=Path)
    args = ap.parse_args(argv)
    sys.stdout.write(render(load_points(args.points), str(args.points)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
