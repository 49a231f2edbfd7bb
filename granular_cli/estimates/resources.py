"""What a run will need, from its spec alone, before any work: memory per worker, peak memory of
assembling the run file and of analyzing it, disk for the checkpoint parts and the output; and a
compute-time estimate from a short calibration (calibration.py).

The figures are upper bounds built from the array sizes: one realization's observables, as each
observable declares them (observe/: its arrays, and what it holds while a realization runs),
the chain and integrator arrays (12 arrays of N + 2), and a fixed allowance per Python process
for the interpreter, numpy, numba and xarray (``BASE_PROCESS``, measured by
scripts/bench_scale.py).  Pure: nothing here runs a kernel (the compute-time estimate that does
is calibration.py).  ``run`` refuses (SpecError, exit 2) what cannot fit in the
memory available or on the output's file system; ``granchain status CONFIG.yaml`` prints them.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Optional


from ..interface.spec import RunSpec, SpecError

GiB = 1024 ** 3
MiB = 1024 ** 2
#: resident memory of one granchain process before any array (interpreter, numpy, numba,
#: xarray, netCDF4, dask): measured 150-260 MB by scripts/bench_scale.py; rounded up
BASE_PROCESS = 300 * MiB
#: bead arrays a worker holds: radii, invm, A, delta, invdelta, K, u, p, 3 scratch, E
CHAIN_ARRAYS = 12
#: bead arrays a saved state holds besides the observables: u, p and slack for the window
STATE_ARRAYS = 3
#: the observables of a realization exist up to 3 times in a worker (recorded, pickled for the
#: parent, saved as a state) and twice in the parent (received, saved as a part)
WORKER_COPIES = 3
PARENT_COPIES = 2


def _human(b: float) -> str:
    if b >= GiB:
        return f"{b / GiB:.1f} GiB"
    if b >= MiB:
        return f"{b / MiB:.0f} MiB"
    if b >= 1024:
        return f"{b / 1024:.0f} KiB"
    return f"{b:.0f} B"


@dataclass(frozen=True)
class Estimate:
    realization_bytes: int  # one finished realization's observables (= one part on disk)
    state_bytes: int  # one saved state of an unfinished realization
    worker_bytes: int  # peak resident memory of one worker
    main_bytes: int  # of the main process while realizations arrive
    assembly_bytes: int  # of the main process while it writes the run file
    analysis_bytes: int  # of granchain analyze on the run file
    parts_bytes: int  # the checkpoint folder of the whole ensemble
    output_bytes: int  # the run file, before compression (an upper bound)
    n_jobs: int  # the workers (with an engine of batch > 1: at most one per group)
    size_key: Optional[str] = None  # the spec key of the observable that weighs most
    batch: int = 1  # the realizations a worker holds at once (the engine's batch)

    def size_keys(self) -> str:
        """What to reduce: chain.N, and the key of the heaviest observable if it has one."""
        return f"chain.N or {self.size_key}" if self.size_key else "chain.N"

    @property
    def run_memory(self) -> int:
        return self.n_jobs * self.worker_bytes + self.main_bytes

    def lines(self) -> list[str]:
        return [
            f"memory: {_human(self.worker_bytes)} per worker x {self.n_jobs} + "
            f"{_human(self.main_bytes)} main = {_human(self.run_memory)} while running; "
            f"{_human(self.assembly_bytes)} assembling the run file; "
            f"{_human(self.analysis_bytes)} for granchain analyze",
            f"disk: {_human(self.parts_bytes)} of checkpoint parts "
            f"({_human(self.realization_bytes)} per realization) + up to "
            f"{_human(self.output_bytes)} for the run file (compressed: usually much less)",
        ]


def estimate(spec: RunSpec, n_jobs: int = 1) -> Estimate:
    """The resource estimate of ``spec`` run by ``n_jobs`` workers (each holding the engine's
    batch of realizations at once, and no more workers than groups), summed from what the
    observables declare (observe/: ``part_bytes``, ``work_bytes``, ``largest_variable_bytes``);
    a spec with dt: auto is estimated with the smallest candidate's grid: an upper bound."""
    from .. import observe
    from ..ensemble.engines import engine_of
    from ..observe.status import RECORD
    from .timestep import DT_CANDIDATES

    it = spec.integration
    sched = observe.make_schedule(spec, DT_CANDIDATES[-1] if it.dt == "auto" else it.dt)
    R = spec.ensemble.realizations
    bead = 8 * (spec.chain.N + 2)
    per_real = 8 * len(RECORD)  # the run's own record of each realization (observe/status.py)
    parts = R * per_real
    listed = work = series = 0
    big = bead
    heaviest = (0, None)
    for row in observe.active(spec):
        b = row.part_bytes(spec, sched)
        if row.size_key and b > heaviest[0]:
            heaviest = (b, row.size_key)
        which = row.realizations(spec)
        if which is None:  # every realization records it
            per_real += b
            parts += R * b
            if row.schedule == "samples":
                series += b
        else:
            listed += b
            parts += len(set(which)) * b
        work += row.work_bytes(spec)
        big = max(big, row.largest_variable_bytes(spec, sched))
    largest = per_real + listed  # the largest realization's arrays
    state = largest + work + STATE_ARRAYS * bead
    worker = BASE_PROCESS + CHAIN_ARRAYS * bead + work + WORKER_COPIES * largest
    batch = max(1, min(int(engine_of(spec).batch), R))
    if batch > 1:  # a worker holds its group's realizations side by side; fewer workers
        worker = BASE_PROCESS + batch * (CHAIN_ARRAYS * bead + work + WORKER_COPIES * largest)
        n_jobs = min(max(1, n_jobs), -(-R // batch))
    main = BASE_PROCESS + PARENT_COPIES * largest + 64 * R  # + a few numbers per realization
    assembly = BASE_PROCESS + 4 * big + 8 * 8 * R + 64 * MiB  # + netCDF chunk cache
    analysis = BASE_PROCESS + 3 * big + series * R + 64 * MiB
    return Estimate(per_real, state, worker, main, assembly, analysis, parts,
                    parts + 64 * 1024, max(1, n_jobs), heaviest[1], batch)


def _machine_memory() -> Optional[int]:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def available_memory(root: Optional[Path] = None, self_cgroup: Optional[str] = None
                     ) -> Optional[int]:
    """Bytes this process may still use: MemAvailable of /proc/meminfo, or less where the
    process's cgroup (a batch job's, a container's) has a memory limit: the limit less what
    the cgroup uses but cannot give back (usage less its inactive file cache).  None where
    neither can be read.  ``root``/``self_cgroup``: cgroup_limits'."""
    mem = _machine_memory()
    lim = cgroup_limits(root, self_cgroup).memory_available
    if lim is None:
        return mem
    return lim if mem is None else min(mem, lim)


def available_cpus(root: Optional[Path] = None, self_cgroup: Optional[str] = None) -> int:
    """The cores this process may use: those of its CPU affinity (``taskset``, a batch job's
    cpuset), and no more than its cgroup's CPU quota rounded up (as loky counts them)."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        n = os.cpu_count() or 1
    quota = cgroup_limits(root, self_cgroup).cpus
    return max(1, min(n, math.ceil(quota)) if quota is not None else n)


@dataclass(frozen=True)
class CgroupLimits:
    memory_available: Optional[int]  # the tightest limit less usage over the hierarchy
    cpus: Optional[float]  # the tightest CPU quota / period over the hierarchy


def _read_int(path: Path) -> Optional[int]:
    try:
        text = path.read_text().split()
    except OSError:
        return None
    try:
        return int(text[0]) if text and text[0] != "max" else None
    except ValueError:
        return None


def _inactive_file(folder: Path, key: str) -> int:
    try:
        for line in (folder / "memory.stat").read_text().splitlines():
            name, _, value = line.partition(" ")
            if name == key:
                return int(value)
    except (OSError, ValueError):
        pass
    return 0


def _cgroup_dirs(root: Path, self_cgroup: str, controller: str) -> list[Path]:
    """The cgroup folders of this process for ``controller`` ("" for cgroup v2), its own and
    every ancestor up to the root: a limit anywhere above it applies too."""
    out = []
    for line in self_cgroup.splitlines():
        parts = line.strip().split(":", 2)
        if len(parts) != 3 or (controller not in parts[1].split(",") if controller
                               else parts[0] != "0"):
            continue
        base = root / parts[1] if controller else root
        if controller and not base.exists():  # e.g. cpu,cpuacct mounted as one folder
            base = next((d for d in root.glob(f"*{controller}*") if d.is_dir()), base)
        rel = Path(parts[2].lstrip("/"))
        while True:
            out.append(base / rel)
            if rel == Path("."):
                break
            rel = rel.parent
    return out


def cgroup_limits(root: Optional[Path] = None, self_cgroup: Optional[str] = None
                  ) -> CgroupLimits:
    """The memory and CPU limits of this process's cgroups, v2 (``memory.max``,
    ``memory.current``, ``cpu.max``) or v1 (``memory/memory.limit_in_bytes``,
    ``memory.usage_in_bytes``, ``cpu/cpu.cfs_quota_us`` / ``cpu.cfs_period_us``).  ``root``:
    the cgroup file system (default ``$GRANCHAIN_CGROUP_ROOT`` or /sys/fs/cgroup);
    ``self_cgroup``: the text of /proc/self/cgroup (which cgroup this process is in)."""
    root = Path(root or os.environ.get("GRANCHAIN_CGROUP_ROOT") or "/sys/fs/cgroup")
    if self_cgroup is None:
        try:
            self_cgroup = Path("/proc/self/cgroup").read_text()
        except OSError:
            self_cgroup = "0::/"
    mem, cpus = [], []
    for d in _cgroup_dirs(root, self_cgroup, ""):  # v2
        limit, used = _read_int(d / "memory.max"), _read_int(d / "memory.current")
        if limit is not None:
            mem.append(limit - max(0, (used or 0) - _inactive_file(d, "inactive_file")))
        q = (d / "cpu.max").read_text().split() if (d / "cpu.max").is_file() else []
        if len(q) == 2 and q[0] != "max":
            cpus.append(int(q[0]) / int(q[1]))
    for d in _cgroup_dirs(root, self_cgroup, "memory"):  # v1
        limit, used = _read_int(d / "memory.limit_in_bytes"), _read_int(d / "memory.usage_in_bytes")
        if limit is not None and limit < 2 ** 62:  # v1 says "no limit" with ~2^63
            mem.append(limit - max(0, (used or 0) - _inactive_file(d, "total_inactive_file")))
    for d in _cgroup_dirs(root, self_cgroup, "cpu"):
        quota, period = _read_int(d / "cpu.cfs_quota_us"), _read_int(d / "cpu.cfs_period_us")
        if quota is not None and quota > 0 and period:
            cpus.append(quota / period)
    return CgroupLimits(max(0, min(mem)) if mem else None, min(cpus) if cpus else None)


def free_disk(path: Path) -> Optional[int]:
    """Free bytes on the file system that holds ``path`` (its nearest existing ancestor)."""
    p = Path(path).absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        return shutil.disk_usage(p).free
    except OSError:
        return None


def _existing_parts(output: Path) -> int:
    from ..ensemble.checkpoint import parts_folder

    folder = parts_folder(output)
    if not folder.is_dir():
        return 0
    return sum(1 for _ in folder.glob("r*.npz"))


def check_resources(spec: RunSpec, output: Path, n_jobs: int,
                    local_workers: bool = True) -> list[str]:
    """Refuse (SpecError, one line) a run whose estimate does not fit the available memory or
    whose checkpoint parts do not fit the free space of the output's file system; return
    warnings (the run file may not fit beside the parts).  ``local_workers``: False for Dask,
    whose workers' memory is not this machine's (only the main process is checked here)."""
    e = estimate(spec, n_jobs)
    mem = available_memory()
    warnings = []
    if mem is not None and not local_workers and max(e.main_bytes, e.assembly_bytes) > mem:
        raise SpecError(f"resources: the main process needs about "
                        f"{_human(max(e.main_bytes, e.assembly_bytes))} of memory but "
                        f"{_human(mem)} is available; reduce {e.size_keys()}")
    if mem is not None and local_workers and e.run_memory > mem:
        hint = (f"reduce {e.size_keys()}" + (", or run with fewer -j workers" if e.n_jobs > 1
                                             else ""))
        raise SpecError(f"resources: the run needs about {_human(e.run_memory)} of memory "
                        f"({e.n_jobs} worker(s) x {_human(e.worker_bytes)} + the main process) but "
                        f"{_human(mem)} is available; {hint}")
    free = free_disk(Path(output).parent)
    remaining = max(0, spec.ensemble.realizations - _existing_parts(Path(output)))
    need = remaining * e.realization_bytes + e.n_jobs * e.batch * e.state_bytes
    if free is not None and need > free:
        raise SpecError(f"resources: the checkpoint parts need about {_human(need)} on the file "
                        f"system of '{Path(output).parent}' but {_human(free)} is free; reduce "
                        f"ensemble.realizations, {e.size_keys()}, or choose another -o PATH")
    if free is not None and need + e.output_bytes > free:
        warnings.append(f"resources: the run file (up to {_human(e.output_bytes)} before "
                        f"compression) may not fit beside the parts on '{Path(output).parent}' "
                        f"({_human(free)} free): the final write could fail (exit 6, parts kept)")
    return warnings


