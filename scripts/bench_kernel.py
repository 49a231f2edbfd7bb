#!/usr/bin/env python
"""Kernel throughput: bead-steps per second of each method on N = 2e4, beside a pure x^(3/2) loop.

    python scripts/bench_kernel.py [--N 20000] [--steps 2000] [--repeat 3] [--watch 200]
                                   [--law-method SABA2C] [--rounds 3] [--laws-only]

Single core (no pool).  Prints the machine, each method's bead-steps/s, its contact
evaluations/s (force evaluations per step x contacts), and the ratio of the latter to the rate
of a pure x^(3/2) loop measured in the same run: the arithmetic bound (one sqrt per contact).
Then the cost of the gap watch (observe.gaps: ``--watch`` contacts around n0 checked before
every kick): each method's time with the watch over its time without, measured in turn.
Last, the cost of tangent dynamics (observe.lyapunov, docs/CHAOS.md): each method with a
tangent map, its time with a deviation vector over its time without (goal <= 2), in turn.
Then the contact laws (spec key ``model``: Hertz, harmonic, fput3, fput4; docs/MODEL.md §7) with
one method and dt = 0.1 on the same state, interleaved over ``--rounds`` rounds (the machine
drifts): each law's bead-steps/s (best of all its timings) and its ratio to Hertz's.
``--laws-only`` runs only that last part.  ``--vectors 1,2,4,8`` (with ``--vectors-only``: only
it) times ABA864 carrying k deviation vectors as observe.gali does (a tangents.TangentSet,
orthonormalized every check_time inside each advance), over the time without, interleaved.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from numba import njit

from granular_cli import METHODS, Stepper, make_chain, spec_from_dict
from granular_cli.initial import initial_state
from granular_cli.stepper import Tangent, TangentSet
from granular_cli.names import MODEL_NAMES
from granular_cli.numerics.methods import TANGENT_METHODS


@njit(cache=True, error_model="numpy")
def _pow32_loop(x, y, reps):
    for r in range(reps):
        for i in range(x.size):
            y[i] = x[i] * np.sqrt(x[i])
        x[r % x.size] = y[0]  # keep the repetitions from being hoisted


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def best_of(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=20000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--amplitude", type=float, default=1.0)
    ap.add_argument("--watch", type=int, default=200,
                    help="contacts of the gap watch (2 x observe.gaps.half_width)")
    ap.add_argument("--law-method", default="SABA2C", choices=list(METHODS),
                    help="the method the contact laws are timed with")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds of the laws")
    ap.add_argument("--laws-only", action="store_true", help="time only the contact laws")
    ap.add_argument("--vectors", default="", help="k deviation vectors to time, e.g. 1,2,4,8")
    ap.add_argument("--vectors-only", action="store_true", help="time only the k vectors")
    a = ap.parse_args()

    print(f"machine: {machine()}")
    print(f"N = {a.N}, {a.steps} steps, best of {a.repeat}, one core")
    if a.vectors_only:
        vectors(a)
        return
    if not a.laws_only:
        methods_watch_tangent(a)
    laws(a)
    if a.vectors:
        vectors(a)


def _active_state(spec, chain):
    """The initial state of spec, overwritten by small random displacements (whole chain)."""
    u0, p0 = initial_state(spec, chain)
    u0[:] = 1e-3 * np.random.default_rng(1).standard_normal(u0.size)  # whole chain active
    u0[[0, -1]] = 0.0
    return u0, p0


def laws(a):
    """bead-steps/s of each contact law with one method, interleaved rounds, ratio to Hertz."""
    print(f"contact laws with {a.law_method}, dt = 0.1, {a.rounds} interleaved rounds "
          f"(best of {a.repeat} each): bead-steps/s and ratio to hertz")
    runs = {}
    for model in MODEL_NAMES:
        spec = spec_from_dict({"model": model, "chain": {"N": a.N},
                               "ensemble": {"realizations": 1}})
        chain = make_chain(spec, 0)
        st = Stepper(chain, a.law_method, 0.1)
        u0, p0 = _active_state(spec, chain)
        st.advance(u0.copy(), p0.copy(), 2)  # compile
        runs[model] = (st, u0, p0)
    best = {}
    for _ in range(a.rounds):
        for model, (st, u0, p0) in runs.items():
            def go():
                u, p = u0.copy(), p0.copy()
                st.advance(u, p, a.steps)

            best[model] = min(best.get(model, float("inf")), best_of(go, a.repeat))
    for model in MODEL_NAMES:
        rate = a.N * a.steps / best[model]
        print(f"{model:8s} {rate:13.3e} {best['hertz'] / best[model]:6.2f}")


def methods_watch_tangent(a):
    """The methods on the Hertz chain, the gap watch's cost, tangent dynamics' cost."""
    x = np.random.default_rng(0).random(a.N + 1) + 0.5
    reps = max(1, a.steps)
    y = np.empty_like(x)
    _pow32_loop(x, y, 1)
    t = best_of(lambda: _pow32_loop(x, y, reps), a.repeat)
    pure = x.size * reps / t
    print(f"pure x^(3/2) loop: {pure:.3e} evaluations/s")
    print(f"{'method':8s} {'bead-steps/s':>13s} {'f-evals/step':>12s} {'contact evals/s':>16s} "
          f"{'ratio to x^3/2':>14s}")
    spec = spec_from_dict({"chain": {"N": a.N}, "excitation": {"amplitude": a.amplitude},
                           "ensemble": {"realizations": 1}})
    chain = make_chain(spec, 0)
    for name, m in METHODS.items():
        st = Stepper(chain, name, 0.1)
        u0, p0 = initial_state(spec, chain)
        u0[:] = 1e-3 * np.random.default_rng(1).standard_normal(u0.size)  # whole chain active
        u0[[0, -1]] = 0.0
        st.advance(u0.copy(), p0.copy(), 2)  # compile

        def go():
            u, p = u0.copy(), p0.copy()
            st.advance(u, p, a.steps)

        t = best_of(go, a.repeat)
        rate = a.N * a.steps / t
        fe = m.force_evaluations_per_step()
        print(f"{name:8s} {rate:13.3e} {fe:12d} {rate * fe:16.3e} {rate * fe / pure:14.2f}")

    n0 = spec.site
    contacts = np.arange(max(1, n0 - a.watch // 2 + 1), min(a.N + 1, n0 + a.watch // 2) + 1)
    print(f"gap watch of {contacts.size} contacts before every kick: time with / without")
    for name in METHODS:
        times = {}
        for watched in (False, True, False, True):  # interleaved: the machine drifts
            st = Stepper(chain, name, 0.1)
            if watched:
                st.watch(contacts)
            u0, p0 = initial_state(spec, chain)
            u0[:] = 1e-3 * np.random.default_rng(1).standard_normal(u0.size)
            u0[[0, -1]] = 0.0
            st.advance(u0.copy(), p0.copy(), 2)

            def go():
                u, p = u0.copy(), p0.copy()
                st.advance(u, p, a.steps)

            times[watched] = min(times.get(watched, float("inf")), best_of(go, a.repeat))
        print(f"{name:8s} {times[True] / times[False]:6.3f}")

    print("tangent dynamics (a deviation vector through every stage): time with / without")
    for name in TANGENT_METHODS:
        times = {}
        for tangent in (False, True, False, True):  # interleaved: the machine drifts
            st = Stepper(chain, name, 0.1)
            u0, p0 = initial_state(spec, chain)
            u0[:] = 1e-3 * np.random.default_rng(1).standard_normal(u0.size)
            u0[[0, -1]] = 0.0
            w0 = np.random.default_rng(2).standard_normal((2, u0.size))
            w0[:, [0, -1]] = 0.0

            def go():
                u, p = u0.copy(), p0.copy()
                if tangent:
                    st.follow(Tangent(w0[0].copy(), w0[1].copy()))
                st.advance(u, p, a.steps)

            go()  # compile
            times[tangent] = min(times.get(tangent, float("inf")), best_of(go, a.repeat))
        print(f"{name:8s} {times[True] / times[False]:6.3f}")


def vectors(a):
    """ABA864 with k deviation vectors (a TangentSet, as observe.gali), time over time without,
    interleaved rounds; and the extra time per vector."""
    spec = spec_from_dict({"model": "hertz", "chain": {"N": a.N, "alpha": 2.0,
                                                        "precompression": True},
                           "excitation": {"kind": "displacement", "amplitude": a.amplitude},
                           "ensemble": {"realizations": 1, "seed": 1},
                           "integration": {"method": "ABA864", "dt": 0.1, "t_max": 1.0},
                           "output": {"path": "bench.nc"}})
    chain = make_chain(spec, 0)
    ks = [0] + [int(k) for k in a.vectors.split(",") if k]
    u0, p0 = initial_state(spec, chain)
    u0[:] = 1e-3 * np.random.default_rng(1).standard_normal(u0.size)
    u0[[0, -1]] = 0.0
    w0 = np.random.default_rng(2).standard_normal((2, max(ks), u0.size))
    w0[:, :, [0, -1]] = 0.0
    times = {}
    for _ in range(a.rounds):
        for k in ks:
            st = Stepper(chain, "ABA864", 0.1)

            def go():
                u, p = u0.copy(), p0.copy()
                if k:
                    st.follow(TangentSet(w0[0, :k].copy(), w0[1, :k].copy()))
                st.advance(u, p, a.steps)

            go()  # compile
            times[k] = min(times.get(k, float("inf")), best_of(go, a.repeat))
    print(f"ABA864 with k deviation vectors (TangentSet, orthonormalized every "
          f"{TangentSet.check_time:g} time units), N = {a.N}, {a.steps} steps of 0.1:")
    print(f"{'k':>3s} {'time/s':>8s} {'/ without':>10s} {'per vector':>11s}")
    for k in ks:
        r = times[k] / times[0]
        per = (r - 1) / k if k else float("nan")
        print(f"{k:3d} {times[k]:8.3f} {r:10.2f} {per:11.2f}")


if __name__ == "__main__":
    main()
