#!/usr/bin/env python
"""Two checkouts' kernels timed against each other, interleaved in one run.

    python scripts/bench_compare.py A_DIR B_DIR [--rounds 3] [--calls 25] [-- BENCH_KERNEL_ARGS]

Each side runs with PYTHONPATH=its checkout and a numba cache of its own (A_DIR-nbcache,
B_DIR-nbcache), so the two never share a compiled kernel.  Two parts, both alternating A and B
(ABBA order), so that a drift of the shared machine's load hits both alike:

1. ``--rounds``: each checkout's own scripts/bench_kernel.py in a subprocess, ``rounds`` times
   each; per quantity (bead-steps/s of each method, gap watch and tangent ratios) the values of
   every round and the median ratio B/A with the range of the paired ratios.
2. ``--calls``: one long-lived worker process per checkout; ``calls`` paired timings of a few
   small cases, from 300 steps of each method on the whole chain (N = 2e4) to 3000
   ``Stepper.advance`` calls of one step on N = 200 (the Python-side cost of a call), and whole
   realizations (run_realization) of small specs.  Every timing also compares a checksum of
   the results: the two checkouts must give the same numbers.  Prints the median time ratio
   B/A, its quartiles and range.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics as st
import subprocess
import sys
import time

HERE = os.path.abspath(__file__)


def _env(tree):
    return dict(os.environ, PYTHONPATH=tree, GRANCHAIN_CACHE_DIR=tree.rstrip("/") + "-nbcache")


def _parse_bench(txt):
    d, sec = {}, "rate"
    for ln in txt.splitlines():
        if ln.startswith("gap watch"):
            sec = "watch"
        elif ln.startswith("tangent dynamics"):
            sec = "tangent"
        m = re.match(r"^(\w+)\s+([\d.e+]+)\s+\d+\s+[\d.e+]+\s+[\d.]+$", ln)
        if m and sec == "rate":
            d[m[1]] = float(m[2])
        m = re.match(r"^(\w+)\s+([\d.]+)$", ln)
        if m and sec != "rate":
            d[f"{sec} {m[1]}"] = float(m[2])
        m = re.match(r"pure x\^\(3/2\) loop: ([\d.e+]+)", ln)
        if m:
            d["x^3/2 loop"] = float(m[1])
    return d


def _order(r):
    return ("A", "B") if r % 2 == 0 else ("B", "A")


def bench_rounds(trees, rounds, extra):
    res = {"A": [], "B": []}
    for r in range(rounds):
        for s in _order(r):
            out = subprocess.run([sys.executable, os.path.join(trees[s], "scripts/bench_kernel.py"),
                                  *extra], env=_env(trees[s]), capture_output=True, text=True,
                                 check=True).stdout
            res[s].append(_parse_bench(out))
            print(f"  round {r + 1} {s} done", flush=True)
    print(f"{'quantity':18s} {'A (each round)':30s} {'B (each round)':30s} B/A median [range]")
    for k in res["A"][0]:
        a, b = [x[k] for x in res["A"]], [x[k] for x in res["B"]]
        pairs = [y / x for x, y in zip(a, b)]
        f = " ".join
        print(f"{k:18s} {f(f'{x:.3g}' for x in a):30s} {f(f'{x:.3g}' for x in b):30s} "
              f"{st.median(b) / st.median(a):.3f} [{min(pairs):.2f}..{max(pairs):.2f}]")


# -- part 2: the worker (runs inside one checkout) ----------------------------------------------

def _worker():
    import numpy as np

    from granular_cli import Stepper, make_chain, run_realization, spec_from_dict
    from granular_cli.initial import initial_state
    from granular_cli.stepper import Tangent

    def spec(**over):
        d = {"model": "hertz", "chain": {"N": 200, "alpha": 2.0, "precompression": True},
             "excitation": {"kind": "displacement", "amplitude": 1.0},
             "ensemble": {"realizations": 1, "seed": 7},
             "integration": {"method": "SABA2C", "dt": 0.1, "t_max": 50.0},
             "output": {"path": "run.nc", "points_per_decade": 20}}
        for key, val in over.items():
            *path, last = key.split(".")
            node = d
            for p in path:
                node = node.setdefault(p, {})
            node[last] = val
        return spec_from_dict(d)

    cases = [(f"{m}, N = 2e4, 300 steps", (m, False, 20000, 300, 300))
             for m in ("ABA2", "SABA2", "SABA2C", "ABA864", "YOSHIDA4")]
    cases += [("ABA864 + tangent, 150 steps", ("ABA864", True, 20000, 150, 150)),
              ("3000 calls of 1 step, N = 200", ("ABA2", False, 200, 3000, 1)),
              ("realization N = 200, t = 50", spec()),
              ("realization N = 2000, t = 500 ABA864, gaps",
               spec(**{"chain.N": 2000, "integration.t_max": 500.0,
                       "integration.method": "ABA864",
                       "observe.gaps": {"half_width": 20, "interval": 5.0}}))]
    chains = {}

    def run(i):
        what = cases[i][1]
        if not isinstance(what, tuple):
            t0 = time.perf_counter()
            out = run_realization(what, 0)
            dt = time.perf_counter() - t0
            # the numbers of the realization (its chain_hash is an identity, not a number)
            return dt, float(sum(np.nansum(np.abs(np.asarray(v, dtype=float)))
                                 for k, v in out.items()
                                 if k != "chain_hash" and np.asarray(v).dtype.kind in "fiu"))
        m, tangent, N, steps, chunk = what
        if N not in chains:
            s = spec(**{"chain.N": N})
            ch = make_chain(s, 0)
            u0, p0 = initial_state(s, ch)
            u0[:] = 1e-3 * np.random.default_rng(1).standard_normal(u0.size)  # all active
            u0[[0, -1]] = 0.0
            w0 = np.random.default_rng(2).standard_normal((2, u0.size))
            w0[:, [0, -1]] = 0.0
            chains[N] = ch, u0, p0, w0
        ch, u0, p0, w0 = chains[N]
        stp = Stepper(ch, m, 0.1)
        if tangent:
            stp.follow(Tangent(w0[0].copy(), w0[1].copy()))
        u, p = u0.copy(), p0.copy()
        t0 = time.perf_counter()
        for _ in range(steps // chunk):
            stp.advance(u, p, chunk)
        dt = time.perf_counter() - t0
        chk = float(np.abs(u).sum() + np.abs(p).sum())
        return dt, chk + (float(np.abs(stp.tangent.du).sum()) if tangent else 0.0)

    for i in range(len(cases)):
        run(i)  # compile or load the kernels
    print("\t".join(name for name, _ in cases), flush=True)
    for line in sys.stdin:
        dt, chk = run(int(line))
        print(f"{dt!r} {chk!r}", flush=True)


def paired_calls(trees, calls):
    procs = {s: subprocess.Popen([sys.executable, HERE, "--worker"], env=_env(t), text=True,
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE)
             for s, t in trees.items()}
    names = {s: p.stdout.readline().rstrip("\n").split("\t") for s, p in procs.items()}
    assert names["A"] == names["B"]

    def ask(s, i):
        procs[s].stdin.write(f"{i}\n")
        procs[s].stdin.flush()
        t, c = procs[s].stdout.readline().split()
        return float(t), float(c)

    times = {(s, i): [] for s in procs for i in range(len(names["A"]))}
    same = True
    for r in range(calls):
        for i in range(len(names["A"])):
            got = {s: ask(s, i) for s in _order(r + i)}
            same &= got["A"][1] == got["B"][1]
            for s in got:
                times[(s, i)].append(got[s][0])
    for p in procs.values():
        p.stdin.close()
        p.wait()
    print(f"same results in every paired timing: {same}")
    print(f"{'case':44s} {'A median s':>10s} {'B median s':>10s}  B/A: median [quartiles] (range)")
    for i, name in enumerate(names["A"]):
        a, b = times[("A", i)], times[("B", i)]
        rat = sorted(y / x for x, y in zip(a, b))
        q = st.quantiles(rat, n=4)
        print(f"{name:44s} {st.median(a):10.4f} {st.median(b):10.4f}  {st.median(rat):.3f} "
              f"[{q[0]:.3f}..{q[2]:.3f}] ({rat[0]:.2f}..{rat[-1]:.2f})")
    return same


def main():
    if sys.argv[1:2] == ["--worker"]:
        return _worker()
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[:argv.index("--")] if "--" in argv else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", help="checkout A (e.g. a worktree of the reference commit)")
    ap.add_argument("b", help="checkout B")
    ap.add_argument("--rounds", type=int, default=3, help="bench_kernel.py runs per side (0: none)")
    ap.add_argument("--calls", type=int, default=25, help="paired timings per case (0: none)")
    a = ap.parse_args(argv)
    trees = {"A": os.path.abspath(a.a), "B": os.path.abspath(a.b)}
    print(f"A = {trees['A']}\nB = {trees['B']}\n{time.strftime('%Y-%m-%d %H:%M %Z')}", flush=True)
    if a.rounds:
        bench_rounds(trees, a.rounds, extra)
    if a.calls and not paired_calls(trees, a.calls):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
