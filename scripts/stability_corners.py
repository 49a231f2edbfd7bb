#!/usr/bin/env python
"""The largest safe dt per method and amplitude, and the linear limits, for docs/STABILITY.md.

    python scripts/stability_corners.py [--N 2000] [--t-max 1000]

For each method and excitation (alpha = 2, realization 0): going down a grid of dt, the largest
dt that runs to t_max without blowing up (energy error <= 0.1 and finite) and the largest dt
whose largest energy error is <= 1e-4.  Also each method's linear stability limit and the
resulting dt limit for alpha = 1, 2, 10 (chain at rest).
"""

from __future__ import annotations

import argparse

import numpy as np

import granular_cli as gc
from granular_cli.stability import dt_limit, stability_limit

from bench_kernel import machine

DTS = (2.0, 1.5, 1.2, 1.0, 0.8, 0.6, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1, 0.05, 0.02, 0.01, 0.005,
       0.002)
CASES = [("u=1e-10", "displacement", 1e-10, True), ("u=0.01", "displacement", 0.01, True),
         ("u=1", "displacement", 1.0, True), ("u=100", "displacement", 100.0, True),
         ("u=1000", "displacement", 1000.0, True), ("udot=1000", "momentum", 1000.0, True),
         ("F=0,u=1", "displacement", 1.0, False), ("F=0,udot=1", "momentum", 1.0, False)]


def spec(method, kind, amp, pre, dt, N, t_max, alpha=2.0):
    return gc.spec_from_dict({
        "chain": {"N": N, "alpha": alpha, "precompression": pre},
        "excitation": {"kind": kind, "amplitude": amp}, "ensemble": {"realizations": 1},
        "integration": {"method": method, "dt": dt, "t_max": t_max},
        "output": {"points_per_decade": 20}})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=2000)
    ap.add_argument("--t-max", type=float, default=1000.0)
    a = ap.parse_args()
    print(f"machine: {machine()}; alpha = 2, N = {a.N}, t_max = {a.t_max:g}, realization 0")
    print("\nlinear limits (chain at rest): method, dt*w_max limit, dt limit for alpha = 1, 2, 10")
    for m in gc.METHODS:
        lims = []
        for alpha in (1.0, 2.0, 10.0):
            s = spec(m, "displacement", 1e-10, True, 0.01, a.N, 1.0, alpha)
            ch = gc.make_chain(s, 0)
            lim = dt_limit(ch, np.zeros(ch.N + 2), m)
            lims.append(f"{lim.dt_safe:.3g}-{lim.dt_unstable:.3g}")
        print(f"| {m} | {stability_limit(m):.4f} | " + " | ".join(lims) + " |")
    print("\nlargest dt without blow-up / with energy error <= 1e-4 (grid: "
          + ", ".join(f"{d:g}" for d in DTS) + ")")
    print("| case | " + " | ".join(gc.METHODS) + " |")
    for label, kind, amp, pre in CASES:
        cells = []
        for m in gc.METHODS:
            stable = accurate = None
            for dt in DTS:
                if dt > a.t_max / 10:
                    continue
                with np.errstate(all="ignore"):
                    r = gc.run_realization(spec(m, kind, amp, pre, dt, a.N, a.t_max), 0)
                ok = np.isnan(r["blow_up_time"])
                err = float(np.nanmax(r["energy_error"])) if ok else np.inf
                if ok and stable is None:
                    stable = dt
                if ok and err <= 1e-4:
                    accurate = dt
                    break
            cells.append(f"{stable if stable else '<0.002'} / {accurate if accurate else '<0.002'}")
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
