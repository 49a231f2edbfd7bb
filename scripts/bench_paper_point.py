#!/usr/bin/env python
"""End-to-end wall time of the paper-scale point, and of a reduced one with variations.

    python scripts/bench_paper_point.py            # reduced runs only (a few minutes)
    python scripts/bench_paper_point.py --full     # also the full point (200 realizations)

The point: Hertz, alpha = 2, displacement u = 1, N = 2e4, t_max = 1e4, all cores, with the
cheapest method found in docs/ACCURACY.md that keeps every realization's energy error <= 1e-4:
ABA864 dt = 0.15 (--method/--dt to change; SABA2C needs dt = 0.05, at dt = 0.1 two of the 200
realizations reach 2e-4).  Reduced: the same with --reduced-realizations realizations,
run three ways in this one invocation: (a) the default (active window on), (b) the window off,
(c) ABA2 at the dt that gives the same largest energy error as (a) (calibrated on the
realization where (a) has its largest error, error ~ dt^q fitted through two probes).  Prints the
machine, wall times, largest energy errors and the ratios to (a).  Nothing is written to disk.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import granular_cli as gc
from granular_cli.ensemble import run_realization

from bench_kernel import machine

POINT = {
    "model": "hertz",
    "chain": {"N": 20000, "alpha": 2.0, "precompression": True},
    "excitation": {"kind": "displacement", "amplitude": 1.0},
    "ensemble": {"realizations": 200, "seed": 1},
    "integration": {"method": "ABA864", "dt": 0.15, "t_max": 10000.0},
    "output": {"points_per_decade": 50},
}


def spec(realizations=None, **integration):
    d = {k: dict(v) if isinstance(v, dict) else v for k, v in POINT.items()}
    d["integration"].update(integration)
    if realizations:
        d["ensemble"]["realizations"] = realizations
    return gc.spec_from_dict(d)


def timed(s, n_jobs):
    t0 = time.perf_counter()
    res = gc.run_realizations(s, n_jobs=n_jobs, progress=False)
    wall = time.perf_counter() - t0
    return wall, max(float(r["energy_error"].max()) for r in res.values()), res


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also run the 200-realization point")
    ap.add_argument("--reduced-realizations", type=int, default=8)
    ap.add_argument("-j", "--n-jobs", type=int, default=-1)
    ap.add_argument("--method", default=POINT["integration"]["method"])
    ap.add_argument("--dt", type=float, default=POINT["integration"]["dt"])
    a = ap.parse_args()
    POINT["integration"].update(method=a.method, dt=a.dt)
    print(f"machine: {machine()}")
    # compile everything once (not timed)
    gc.run_realizations(spec(2, t_max=1.0), n_jobs=a.n_jobs, progress=False)
    gc.run_realizations(spec(2, t_max=1.0, method="ABA2", window=False), n_jobs=a.n_jobs,
                        progress=False)
    R = a.reduced_realizations
    rows = []
    w_a, e_a, res_a = timed(spec(R), a.n_jobs)
    tag = f"{a.method} dt={a.dt:g}"
    rows.append((f"reduced, {tag}, window on", w_a, e_a))
    w_b, e_b, res_b = timed(spec(R, window=False), a.n_jobs)
    same = all(np.array_equal(res_a[i][k], res_b[i][k]) for i in res_a for k in res_a[i])
    rows.append((f"reduced, {tag}, window off", w_b, e_b))
    # ABA2 at equal energy error: on the realization with the largest SABA2C error, fit
    # error = C dt^q through two ABA2 probes and solve for that error
    worst = max(res_a, key=lambda i: float(res_a[i]["energy_error"].max()))
    e0 = float(res_a[worst]["energy_error"].max())
    probes = (0.04, 0.02)
    ep = [float(run_realization(spec(R, method="ABA2", dt=d), worst)["energy_error"].max())
          for d in probes]
    q = math.log(ep[0] / ep[1]) / math.log(probes[0] / probes[1])
    dt_eq = float(f"{probes[1] * (e0 / ep[1]) ** (1 / q):.2g}")
    w_c, e_c, _ = timed(spec(R, method="ABA2", dt=dt_eq), a.n_jobs)
    rows.append((f"reduced, ABA2 dt={dt_eq:g} (equal energy error), window on", w_c, e_c))
    if a.full:
        w_f, e_f, _ = timed(spec(), a.n_jobs)
        rows.append((f"FULL point, 200 realizations, {tag}, window on", w_f, e_f))
    print(f"N = 2e4, t_max = 1e4, reduced = {R} realizations, n_jobs = {a.n_jobs}")
    print(f"{'run':60s} {'wall s':>8s} {'max dE/E':>9s} {'ratio':>6s}")
    for name, w, e in rows:
        print(f"{name:60s} {w:8.1f} {e:9.2e} {w / w_a:6.2f}")
    print(f"window on/off outputs bit-identical: {same}")


if __name__ == "__main__":
    main()
