#!/usr/bin/env python
"""The speed/accuracy trade of every integrator, measured on the paper's regimes.

    python scripts/accuracy_tradeoff.py [--out docs] [--realizations 3] [--t-max 1000]

For every method x dt x regime (alpha = 2; displacement u = 0.01, 1, 100; momentum u-dot = 1;
F = 0 with u = 1), on a few realizations: the largest relative energy error over the run, the
largest error of log10 m2 (per realization, and of the ensemble mean <log10 m2>) against a
tight-dt reference (ABA864, dt = 0.005) at ~12 log-spaced
times that every dt hits exactly (multiples of 1.2), the force
evaluations and the wall time (one core).  Writes OUT/accuracy_tradeoff.csv and the Pareto
plot OUT/accuracy_pareto.png (energy error against cost, one panel per regime).
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import granular_cli as gc

from bench_kernel import machine

REGIMES = {
    "u=0.01": {"excitation": {"kind": "displacement", "amplitude": 0.01}},
    "u=1": {"excitation": {"kind": "displacement", "amplitude": 1.0}},
    "u=100": {"excitation": {"kind": "displacement", "amplitude": 100.0}},
    "udot=1": {"excitation": {"kind": "momentum", "amplitude": 1.0}},
    "F=0,u=1": {"excitation": {"kind": "displacement", "amplitude": 1.0},
                "chain": {"precompression": False}},
}
DTS = (0.4, 0.3, 0.2, 0.1, 0.05, 0.025)
REF = ("ABA864", 0.005)
COMMON = 1.2  # every dt above divides it: m2 is compared at multiples of it, hit exactly


def compare_times(t_max):
    """~12 log-spaced multiples of COMMON in [COMMON, t_max]: times every run samples exactly."""
    k = np.unique(np.rint(np.logspace(0, np.log10(t_max / COMMON), 12)).astype(int))
    return [float(COMMON * i) for i in k if COMMON * i <= t_max]


def m2_at(spec, res):
    """m2(realization, compare time) from the energy-profile snapshots."""
    n = np.arange(spec.chain.N + 2) - spec.site
    return {i: (r["energy_profile"] * n ** 2).sum(axis=1) for i, r in res.items()}


def make_spec(regime, method, dt, R, t_max, N):
    d = {"model": "hertz", "chain": {"N": N, "alpha": 2.0, "precompression": True},
         "ensemble": {"realizations": R, "seed": 11},
         "integration": {"method": method, "dt": dt, "t_max": t_max},
         "output": {"points_per_decade": 20},
         "observe": {"profiles": {"times": compare_times(t_max)}}}
    for k, v in REGIMES[regime].items():
        d.setdefault(k, {}).update(v)
    return gc.spec_from_dict(d)


def measure(regime, method, dt, R, t_max, N):
    s = make_spec(regime, method, dt, R, t_max, N)
    t0 = time.perf_counter()
    with np.errstate(all="ignore"):
        res = gc.run_realizations(s, n_jobs=1, progress=False)
    wall = time.perf_counter() - t0
    return s, res, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs")
    ap.add_argument("--realizations", type=int, default=3)
    ap.add_argument("--t-max", type=float, default=1000.0)
    ap.add_argument("--N", type=int, default=4000)
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"machine: {machine()}; N = {a.N}, t_max = {a.t_max:g}, {a.realizations} realizations")
    # compile all methods first
    for m in gc.METHODS:
        measure("u=1", m, 0.1, 1, 2 * COMMON, 50)
    rows = []
    for regime in REGIMES:
        ref_spec, ref, _ = measure(regime, *REF, a.realizations, a.t_max, a.N)
        ref_lm2 = {i: np.log10(m) for i, m in m2_at(ref_spec, ref).items()}
        for method, m in gc.METHODS.items():
            for dt in DTS:
                s, res, wall = measure(regime, method, dt, a.realizations, a.t_max, a.N)
                n_steps = s.integration.n_steps
                e = max(float(np.max(r["energy_error"])) for r in res.values())
                # log10 m2 against the reference at the common times
                with np.errstate(all="ignore"):
                    lm = {i: np.log10(m) for i, m in m2_at(s, res).items()}
                    lm_err = max(float(np.max(np.abs(lm[i] - ref_lm2[i]))) for i in lm)
                    mean_err = float(np.max(np.abs(np.mean([lm[i] for i in lm], axis=0)
                                                   - np.mean([ref_lm2[i] for i in lm], axis=0))))
                finite = np.isfinite(e) and np.isfinite(lm_err) and e < 1.0
                fevals = n_steps * m.force_evaluations_per_step() * a.realizations
                rows.append({"regime": regime, "method": method, "dt": dt,
                             "energy_error": e if finite else float("nan"),
                             "log10_m2_error": lm_err if finite else float("nan"),
                             "mean_log10_m2_error": mean_err if finite else float("nan"),
                             "force_evaluations": fevals, "wall_s": wall,
                             "stable": int(finite)})
                print(f"{regime:8s} {method:8s} dt={dt:<6g} dE/E={e:9.2e} "
                      f"d(log10 m2)={lm_err:9.2e} d<log10 m2>={mean_err:9.2e} wall={wall:6.2f}s")
    with open(out / "accuracy_tradeoff.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, out / "accuracy_pareto.png", machine())
    print(f"wrote {out / 'accuracy_tradeoff.csv'} and {out / 'accuracy_pareto.png'}")


def plot(rows, path, where):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    regimes = list(dict.fromkeys(r["regime"] for r in rows))
    fig, axes = plt.subplots(1, len(regimes), figsize=(4 * len(regimes), 3.8), sharey=True)
    for ax, reg in zip(np.atleast_1d(axes), regimes):
        for method in gc.METHODS:
            rr = [r for r in rows if r["regime"] == reg and r["method"] == method and r["stable"]]
            if rr:
                ax.loglog([r["wall_s"] for r in rr], [r["energy_error"] for r in rr], "o-",
                          ms=3, label=method)
        ax.set_title(reg)
        ax.set_xlabel("wall time [s]")
        ax.axhline(1e-4, color="0.5", ls="--", lw=0.8)
    np.atleast_1d(axes)[0].set_ylabel("largest |ΔE/E|")
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.suptitle(f"energy error against cost ({where})", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
