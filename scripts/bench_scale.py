#!/usr/bin/env python
"""Peak resident memory of ``granchain run`` and ``granchain analyze`` against the ensemble size.

For N = 2e4, 1e5, 1e6 beads and R = 10, 200 realizations (short t_max, energy profiles at two
times, so that the observables, not the integration, dominate), runs both commands in
subprocesses and samples the resident set size (RSS) of the main process and of every worker
every 20 ms (psutil).  Bounded memory means the figures are flat in R.  Prints a Markdown table
(for docs/PERFORMANCE.md) with the machine it ran on.

    python scripts/bench_scale.py                       # the full table (~10 min, ~6 GB disk)
    python scripts/bench_scale.py --N 20000 --R 10 200  # a part of it
    python scripts/bench_scale.py --code /path/to/other/checkout   # another version's figures
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil
import yaml

ROOT = Path(__file__).resolve().parent.parent


def spec(N: int, R: int) -> dict:
    return {
        "model": "hertz",
        "chain": {"N": N, "alpha": 2.0, "precompression": True},
        "excitation": {"kind": "displacement", "amplitude": 1.0},
        "ensemble": {"realizations": R, "seed": 1},
        "integration": {"method": "SABA2C", "dt": 0.1, "t_max": 20.0},
        "output": {"path": "run.nc", "points_per_decade": 20},
        "observe": {"profiles": {"times": [10.0, 20.0]}},
    }


def peak_rss(cmd: list[str], env: dict, cwd: Path) -> tuple[int, int, float, int]:
    """(peak RSS of the main process, of the largest worker, wall seconds, exit code)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    main = psutil.Process(proc.pid)
    peaks = {"main": 0, "worker": 0}
    done = threading.Event()

    def sample():
        while not done.is_set():
            try:
                peaks["main"] = max(peaks["main"], main.memory_info().rss)
                for c in main.children(recursive=True):
                    try:
                        name = " ".join(c.cmdline())
                        if "resource_tracker" in name:
                            continue
                        peaks["worker"] = max(peaks["worker"], c.memory_info().rss)
                    except psutil.Error:
                        pass
            except psutil.Error:
                pass
            time.sleep(0.02)

    th = threading.Thread(target=sample, daemon=True)
    th.start()
    _, err = proc.communicate()
    done.set()
    th.join()
    if proc.returncode != 0:
        print(err.decode()[-2000:], file=sys.stderr)
    return peaks["main"], peaks["worker"], time.perf_counter() - t0, proc.returncode


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = psutil.virtual_memory().total / 1024 ** 3
    return (f"{cpu}, {os.cpu_count()} cores, {mem:.0f} GiB, Python {platform.python_version()}, "
            f"{platform.system()} {platform.release()}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, nargs="+", default=[20000, 100000, 1000000])
    ap.add_argument("--R", type=int, nargs="+", default=[10, 200])
    ap.add_argument("-j", "--n-jobs", type=int, default=2)
    ap.add_argument("--code", type=Path, default=None,
                    help="run this checkout of granchain instead (PYTHONPATH)")
    ap.add_argument("--workdir", type=Path, default=None, help="scratch folder (default: tmp)")
    args = ap.parse_args()
    env = dict(os.environ)
    code = (args.code or ROOT).resolve()
    env["PYTHONPATH"] = str(code)  # python -m puts the working folder first: run from there
    work = Path(tempfile.mkdtemp(prefix="granchain-scale-", dir=args.workdir))
    cli = [sys.executable, "-m", "granular_cli.cli"]
    version = subprocess.run([*cli, "--version"], env=env, cwd=code, capture_output=True,
                             text=True).stdout.strip()
    print(f"machine: {machine()}")
    print(f"code: {version} ({code}); -j {args.n_jobs}; t_max 20, dt 0.1, "
          f"profiles at t = 10, 20; {time.strftime('%Y-%m-%d')}")
    print()
    print("| N | R | run: main peak | run: largest worker | run wall | parts on disk | "
          "analyze: peak | analyze wall |")
    print("|---|---|---|---|---|---|---|---|")
    for N in args.N:
        for R in args.R:
            d = work / f"N{N}_R{R}"
            d.mkdir()
            sf = d / "spec.yaml"
            sf.write_text(yaml.safe_dump(spec(N, R)))
            out = d / "run.nc"
            m, w, t, rc = peak_rss([*cli, "run", str(sf), "-o", str(out), "-q", "-j",
                                    str(args.n_jobs)], env, code)
            size = out.stat().st_size if out.exists() else 0
            am, _, at, arc = peak_rss([*cli, "analyze", str(out), "-o", str(d / "a.nc"), "-q",
                                       "--bootstrap", "0"], env, code)
            per_part = 8 * (N + 2) * 3 + 6 * 8 * 60  # radii, 2 profiles, the series
            parts = R * per_part
            mib = 1024 ** 2
            print(f"| {N:.0e} | {R} | {m / mib:.0f} MiB | {w / mib:.0f} MiB | {t:.1f} s"
                  f"{'' if rc == 0 else f' (exit {rc})'} | {parts / mib:.0f} MiB "
                  f"(run file {size / mib:.0f} MiB) | {am / mib:.0f} MiB | {at:.1f} s"
                  f"{'' if arc == 0 else f' (exit {arc})'} |", flush=True)
            shutil.rmtree(d, ignore_errors=True)
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
