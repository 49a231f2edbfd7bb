"""``granchain run SPEC --join``: any number of processes, on one machine or on many sharing a
file system, work on one output together.

Each process claims a realization before computing it (claims.py: a claim file in the
checkpoint folder, created with O_CREAT|O_EXCL; a dead claimant's realization is taken over
and continues from its saved state), saves its part as any run does, and looks for the next.
While it computes it holds the output's lock shared, so that a run without --join (which
takes it alone) exits 4 or waits.  When nothing is left to claim it waits, holding nothing,
for the live claims to finish or die; the process that then finds every part there writes
the run file: the ordinary run, which waits for the lock alone and finds the output complete
if another process wrote it first (so the file is written once).
"""

from __future__ import annotations

import os
import socket
import time
from dataclasses import replace
from pathlib import Path
from typing import Callable

from .checkpoint import Checkpoint, OutputLock, StateStore
from .claims import Claims
from .outcome import Interrupted, RunResult
from ..interface.spec import RunSpec

POLL_S = 0.5  # seconds between two looks at the parts and claims while waiting for others


def run_joined(spec: RunSpec, path: Path, opts, setup: Callable, finish: Callable) -> RunResult:
    """Compute realizations of ``spec`` for ``path`` with the other processes that join it.

    ``setup()`` -> (the spec that runs, the open Checkpoint, its StateStore), called holding
    the lock shared; ``finish()``: the ordinary run that writes the run file (a RunResult).
    Returns that result (``computed``, ``computed_s`` set, and ``wall_s`` this process's
    from its start) if this process wrote the file, else a "joined" one.  SIGINT/SIGTERM: the running realization saves its state and releases its claim,
    then Interrupted (exit 5); the others take it over."""
    from .merge import output_state

    t0 = time.perf_counter()
    indices = list(spec.ensemble.indices)
    with OutputLock(path, shared=True):
        if path.exists() and output_state(spec, path)[0] == "complete":  # (no folder made)
            return RunResult(path=path, status="skipped",
                             realizations=spec.ensemble.realizations, wall_s=0.0)
        ran, ckpt, states = setup()
    stop_name = f"STOP.{socket.gethostname()}.{os.getpid()}"
    states = replace(states, stop_name=stop_name)
    claims = Claims(ckpt.folder)
    computed: list[int] = []
    busy = 0.0  # seconds this process spent computing its realizations
    try:
        while True:
            if path.exists() and output_state(spec, path)[0] == "complete":
                break
            have = ckpt.present()
            missing = [i for i in indices if i not in have]
            if not missing:
                result = finish()
                if result.status == "written":
                    result.computed, result.computed_s = len(computed), busy
                    result.wall_s = time.perf_counter() - t0  # this process's, from its start
                    return result
                break
            with OutputLock(path, shared=True):
                began = time.perf_counter()
                worked = _work(ran, missing, ckpt, claims, states, opts, computed, stop_name)
                busy += time.perf_counter() - began if worked else 0.0
            if not worked:  # every missing one is claimed by a live process: wait
                time.sleep(POLL_S)
    finally:
        claims.release_all()
    return RunResult(path=path, status="joined", realizations=len(indices),
                     wall_s=time.perf_counter() - t0, computed=len(computed), computed_s=busy)


def _work(ran: RunSpec, missing: list, ckpt: Checkpoint, claims: Claims, states: StateStore,
          opts, computed: list, stop_name: str) -> bool:
    """Claim up to n_jobs (times the engine's batch) of the realizations ``missing`` (those of
    no live claim) and compute them, saving each part and releasing its claim as it arrives;
    False if none was free."""
    from .backends import iter_realizations, resolve_n_jobs
    from .engines import engine_of
    from .executor import execute

    jobs = resolve_n_jobs(opts.n_jobs, len(missing)) if opts.backend == "loky" else len(missing)
    batch = max(1, int(engine_of(ran).batch))  # each worker takes a group of this many
    mine = []
    for i in missing:
        if len(mine) == jobs * batch:
            break
        if claims.claim(i):
            if i in ckpt.present():  # finished while we looked
                claims.release(i)
            else:
                mine.append(i)
    if not mine:
        return False
    saved, stopped = execute(lambda todo: iter_realizations(
        ran, todo, jobs, opts.strict, opts.backend, opts.scheduler, states),
        mine, ckpt, claims=claims, stop_name=stop_name)
    computed.extend(saved)
    if stopped:
        raise Interrupted(f"stopped by {stopped} (--join: this process's unfinished "
                          f"realizations saved their states and were released; the other "
                          f"processes take them over, or run the same command again)")
    return True
