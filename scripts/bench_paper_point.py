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
realization where (a) has its largest error, error ~ dt^q fitted through two probes), and
(d) SABA2C at dt = 0.1 with energy_tolerance 1e-4 and one retry (a realization over the
tolerance is rerun at dt = 0.05; the full point's realizations over 1e-4 at dt = 0.1 are 146
and 181, so the reduced run also integrates those two).  Prints the machine, wall times,
largest energy errors, retried realizations and the ratios to (a).  Nothing is written to disk.
--retries K (with --tolerance) applies the same to the main runs; --full-retry adds the full
point at SABA2C dt = 0.1 with one retry (ratio to --full's); --skip-reduced runs the full
point(s) only.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import granular_cli as gc
from granular_cli.realization import run_realization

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


def timed(s, n_jobs, realizations=None):
    t0 = time.perf_counter()
    res = gc.run_realizations(s, realizations, n_jobs=n_jobs, progress=False)
    wall = time.perf_counter() - t0
    return wall, max(float(r["energy_error"].max()) for r in res.values()), res


def run_tag(a) -> str:
    return f"{a.method} dt={a.dt:g}" + (f" retries {a.retries}" if a.retries else "")


def retried(res, dt):
    return sorted(i for i, r in res.items() if float(r["dt_used"]) < dt)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also run the 200-realization point")
    ap.add_argument("--full-retry", action="store_true",
                    help="also the 200-realization point with SABA2C dt 0.1, tolerance 1e-4 and "
                         "one retry, in the same invocation (ratio to --full)")
    ap.add_argument("--skip-reduced", action="store_true", help="only the full point(s)")
    ap.add_argument("--reduced-realizations", type=int, default=8)
    ap.add_argument("-j", "--n-jobs", type=int, default=-1)
    ap.add_argument("--method", default=POINT["integration"]["method"])
    ap.add_argument("--dt", type=float, default=POINT["integration"]["dt"])
    ap.add_argument("--retries", type=int, default=0)
    ap.add_argument("--tolerance", type=float, default=1e-4)
    a = ap.parse_args()
    POINT["integration"].update(method=a.method, dt=a.dt)
    if a.retries:
        POINT["integration"].update(retries=a.retries, energy_tolerance=a.tolerance)
    print(f"machine: {machine()}")
    # compile everything once (not timed)
    gc.run_realizations(spec(2, t_max=1.0), n_jobs=a.n_jobs, progress=False)
    gc.run_realizations(spec(2, t_max=1.0, method="ABA2", window=False), n_jobs=a.n_jobs,
                        progress=False)
    R = a.reduced_realizations
    rows = []
    if a.skip_reduced:
        return full_points(a, rows, None)
    w_a, e_a, res_a = timed(spec(R), a.n_jobs)
    tag = run_tag(a)
    rows.append((f"reduced, {tag}, window on", w_a, e_a))
    w_b, e_b, res_b = timed(spec(R, window=False), a.n_jobs)
    same = all(np.array_equal(res_a[i][k], res_b[i][k], equal_nan=True)  # NaN: "never"
               for i in res_a for k in res_a[i])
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
    hard = (146, 181)  # over 1e-4 with SABA2C dt = 0.1 in the full point
    w_d, e_d, res_d = timed(spec(None, method="SABA2C", dt=0.1, energy_tolerance=1e-4,
                                 retries=1), a.n_jobs, list(range(R - len(hard))) + list(hard))
    rows.append((f"reduced + {hard}, SABA2C dt=0.1 retries 1, window on "
                 f"(retried {retried(res_d, 0.1)})", w_d, e_d))
    w_e, e_e, _ = timed(spec(None), a.n_jobs, list(range(R - len(hard))) + list(hard))
    rows.append((f"reduced + {hard}, {tag}, window on", w_e, e_e))
    print(f"(d) / (e), SABA2C dt 0.1 with a retry against {tag} on the same realizations: "
          f"{w_d / w_e:.2f}")
    print(f"window on/off outputs bit-identical: {same}")
    full_points(a, rows, w_a)


def full_points(a, rows, w_ref):
    """The 200-realization point(s) of --full / --full-retry, then the table of all rows."""
    tag = run_tag(a)
    if a.full:
        w_f, e_f, res_f = timed(spec(), a.n_jobs)
        more = f" (retried {retried(res_f, a.dt)})" if a.retries else ""
        rows.append((f"FULL point, 200 realizations, {tag}, window on{more}", w_f, e_f))
        w_ref = w_ref or w_f
    if a.full_retry:
        w_g, e_g, res_g = timed(spec(None, method="SABA2C", dt=0.1, energy_tolerance=1e-4,
                                     retries=1), a.n_jobs)
        rows.append((f"FULL point, SABA2C dt=0.1 retries 1 (retried {retried(res_g, 0.1)})",
                     w_g, e_g))
        w_ref = w_ref or w_g
    print(f"N = 2e4, t_max = 1e4, reduced = {a.reduced_realizations} realizations, "
          f"n_jobs = {a.n_jobs}")
    print(f"{'run':72s} {'wall s':>8s} {'max dE/E':>9s} {'ratio':>6s}")
    for name, w, e in rows:
        print(f"{name:72s} {w:8.1f} {e:9.2e} {w / w_ref:6.2f}")


if __name__ == "__main__":
    main()
