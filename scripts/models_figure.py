#!/usr/bin/env python
"""The four models against one another, as one figure (docs/MODELS.md), from the point files
alone.

    python scripts/models_figure.py POINTS_FOLDER -o docs/models/models_against_hertz.png

Two columns (displacement, momentum) and two rows: β(t_max) of Hertz, fput4, fput3 and harmonic
against the amplitude u (or u̇), each with its 95% bootstrap band; and Δ⟨P⟩*/⟨P⟩*_hertz of
each cheaper model with its paired band (symmetric-log axis, linear within ± 1%), the two
tolerances of the decision table (± 2%, ± 10%) drawn.  A model none of whose realizations
survived at a point, or fewer than a bootstrap band needs (4), is marked × at that amplitude
along the top of the β panel; a point where some of its realizations ran away is drawn hollow
(its values are over those that did not).  No point file yet: no figure, exit 0.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from models_tables import KINDS, TOLERANCES, load_points, pstar_rel  # noqa: E402

MODELS = ("hertz", "fput4", "fput3", "harmonic")
COLORS = {"hertz": "black", "fput4": "C0", "fput3": "C1", "harmonic": "C2"}
TOLERANCES_P = tuple(tol_p for _, tol_p in TOLERANCES)  # ⟨P⟩*'s: 2%, 10%


def series(points: list[dict], kind: str, model: str) -> dict:
    """What the figure draws of one model after one kind of excitation, in increasing u:
    u, beta and its band (lo, hi), rel (Δ⟨P⟩*/⟨P⟩*_hertz) and its band (rel_lo, rel_hi: NaN
    for Hertz, and where nothing was paired), partial (some realizations ran away), and
    ran_away (the amplitudes where no band exists: every, or all but too few, ran away)."""
    nan = float("nan")
    out = {k: [] for k in ("u", "beta", "lo", "hi", "rel", "rel_lo", "rel_hi", "partial")}
    out["ran_away"] = []
    for p in sorted((p for p in points if p["kind"] == kind), key=lambda p: p["amplitude"]):
        e = p["models"].get(model)
        if e is None:
            continue
        u = p["amplitude"]
        if e["beta"] is None:
            if e.get("blown_up"):
                out["ran_away"].append(u)
            continue
        c = e.get("paired")
        ok = c is not None and None not in (c.get("pstar_diff"), *(c.get("pstar_diff_ci") or
                                                                 [None]))
        rel, (rlo, rhi) = pstar_rel(c) if ok else (nan, (nan, nan))
        lo, hi = [nan if v is None else v for v in (e.get("beta_ci") or [None, None])]
        for k, v in zip(out, (u, e["beta"], lo, hi, rel, rlo, rhi, bool(e.get("blown_up")))):
            out[k].append(v)
    return out


def _curve(ax, s: dict, y: str, lo: str, hi: str, color: str, label: str) -> None:
    """One model's series s[y] against s["u"] with its band [s[lo], s[hi]]: filled markers,
    hollow where some realizations ran away."""
    import numpy as np

    u, v = np.array(s["u"]), np.array(s[y])
    full = ~np.array(s["partial"])
    ax.fill_between(u, s[lo], s[hi], color=color, alpha=0.15, lw=0)
    ax.plot(u, v, "-", color=color, lw=1.2, label=label)
    ax.plot(u[full], v[full], "o", color=color, ms=4)
    ax.plot(u[~full], v[~full], "o", mfc="none", color=color, ms=6)


def draw(points: list[dict], output: Path, dpi: float = 150) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), sharex=True)
    legend_col = None
    for col, kind in enumerate(KINDS):
        ax_b, ax_p = axes[0, col], axes[1, col]
        mine = [p for p in points if p["kind"] == kind]
        if mine and legend_col is None:
            legend_col = col
        for model in MODELS:
            s = series(points, kind, model)
            c = COLORS[model]
            if s["u"]:
                _curve(ax_b, s, "beta", "lo", "hi", c, model)
                if model != "hertz":
                    _curve(ax_p, s, "rel", "rel_lo", "rel_hi", c, model)
            if s["ran_away"]:
                y = 1.02 + 0.04 * MODELS.index(model)  # one row a model, above the panel
                ax_b.plot(s["ran_away"], [y] * len(s["ran_away"]), "x", color=c, ms=6,
                          transform=ax_b.get_xaxis_transform(), clip_on=False)
        ax_b.set_xscale("log")
        ax_b.set_title(f"{kind}: t_max = {mine[0]['spec']['t_max']:g}" if mine
                       else f"{kind}: no point", pad=28)
        ax_b.set_ylabel(r"$\beta(t_{\max})$")
        ax_p.set_yscale("symlog", linthresh=0.01)
        for tol, ls in zip(TOLERANCES_P, (":", "--")):
            for sign in (-1, 1):
                ax_p.axhline(sign * tol, color="grey", ls=ls, lw=0.8)
        ax_p.axhline(0, color="black", lw=0.6)
        ax_p.set_ylabel(r"$\Delta\langle P\rangle^* / \langle P\rangle^*_{\rm hertz}$")
        ax_p.set_xlabel("amplitude u" if kind == "displacement" else "amplitude u̇")
    col = legend_col or 0
    axes[0, col].legend(loc="upper left", fontsize=8, title_fontsize=7,
                        title="× none, or fewer than 4, survived; ○ some ran away")
    axes[1, col].legend(loc="lower left", fontsize=8, title="paired bands; ± 2%, ± 10%",
                        title_fontsize=7)
    fig.tight_layout()
    output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(output, dpi=dpi)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("points", type=Path, help="folder of point files KIND_u=AMP.json")
    ap.add_argument("-o", "--output", type=Path, required=True, help="figure file (.png, .pdf)")
    ap.add_argument("--dpi", type=float, default=150)
    args = ap.parse_args(argv)
    points = load_points(args.points)
    if not points:  # nothing done yet: not an error of the study
        print(f"no point file (KIND_u=AMP.json) in {args.points} yet: no figure")
        return 0
    draw(points, args.output, args.dpi)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
