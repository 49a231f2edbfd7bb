#!/usr/bin/env python
"""The amplitude from which an FPUT chain runs away (docs/STABILITY.md, docs/MODEL.md §7).

    python scripts/fput_runaway.py [--N 1000] [--t-max 1000] [--realizations 5] [--dt 0.05 0.01]

The FPUT potentials are unbounded below: for fput4 (K4 < 0) the contact force
K2 delta' (y + y^2/4 - y^3/24), y = x / delta', vanishes again at y = 3 -+ sqrt(33) (a barrier of
1.45 K2 delta'^2 on the stretched side, 33.0 on the compressed side); for fput3 at y = -4
(2.67 K2 delta'^2, stretched).  A contact pushed past its barrier runs away to infinity in a
finite time, and the realization driver flags it (energy error > BLOWUP_ENERGY_ERROR or not
finite: ``blow_up_time``).  For each model, excitation kind and sign and realization
(alpha = 2, SABA2C), bisect the amplitude between one that runs to t_max and one that blows
up, to 0.005, with each dt: the same threshold at every dt says it is the dynamics, not the
integrator.
"""

from __future__ import annotations

import argparse

import numpy as np

import granular_cli as gc
from granular_cli.names import FPUT_MODELS

from bench_kernel import machine


def blows_up(model, kind, amp, realization, N, t_max, dt) -> bool:
    spec = gc.spec_from_dict({
        "model": model, "chain": {"N": N, "alpha": 2.0},
        "excitation": {"kind": kind, "amplitude": amp},
        "ensemble": {"realizations": realization + 1, "seed": 1},
        "integration": {"method": "SABA2C", "dt": dt, "t_max": t_max},
        "output": {"points_per_decade": 10}})
    with np.errstate(all="ignore"):
        return bool(np.isfinite(gc.run_realization(spec, realization)["blow_up_time"]))


def threshold(model, kind, sign, realization, N, t_max, dt, lo=0.5, hi=8.0, tol=0.005):
    """(largest amplitude seen to run to t_max, smallest seen to blow up)."""
    args = (realization, N, t_max, dt)
    assert not blows_up(model, kind, sign * lo, *args) and blows_up(model, kind, sign * hi, *args)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if blows_up(model, kind, sign * mid, *args):
            hi = mid
        else:
            lo = mid
    return lo, hi


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=1000)
    ap.add_argument("--t-max", type=float, default=1000.0)
    ap.add_argument("--realizations", type=int, default=5)
    ap.add_argument("--dt", type=float, nargs="+", default=[0.05, 0.01])
    a = ap.parse_args()
    print(f"machine: {machine()}; alpha = 2, N = {a.N}, t_max = {a.t_max:g}, SABA2C, seed 1")
    print("| model | excitation | " + " | ".join(f"dt = {dt:g}" for dt in a.dt) + " |")
    for model in FPUT_MODELS:
        for kind in ("displacement", "momentum"):
            for sign in (1, -1):
                cells = []
                for dt in a.dt:
                    th = [threshold(model, kind, sign, r, a.N, a.t_max, dt)
                          for r in range(a.realizations)]
                    his = [h for _, h in th]
                    cells.append(f"{min(his):.3f} .. {max(his):.3f}")
                name = "u" if kind == "displacement" else "udot"
                print(f"| {model} | {name} {'>' if sign > 0 else '<'} 0 | " + " | ".join(cells)
                      + " |", flush=True)


if __name__ == "__main__":
    main()
