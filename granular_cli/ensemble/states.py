"""What a worker keeps of an unfinished realization and what it watches: its saved state
(``sNNNNNN.npz`` in the checkpoint folder, for a resumed run to continue bit for bit), the
fraction of its steps it has reached (``tNNNNNN.progress``, for the progress bar), the stop
file and its own SIGINT / SIGTERM, and its parent process (a worker whose granchain process is
gone exits: nobody would collect what it computes).  checkpoint.py's Checkpoint holds the
finished parts beside them."""

from __future__ import annotations

import os
import signal
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional

from .files import BadPart, VersionMismatch, load_verified, save_verified

#: the exit status of a worker whose parent granchain process is gone (EX_SOFTWARE of
#: sysexits.h): nobody would collect what it computes
ORPHAN_EXIT = 70


def _exit_if_orphaned(parent_pid: Optional[int]) -> None:
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(ORPHAN_EXIT)



# -- saved states of unfinished realizations, stop requests, the parent -------------------------

_signalled_at = 0.0  # when this worker last got SIGINT/SIGTERM (StateStore.worker's handler)
_handlers = False  # the handler is installed in this worker process (for good: an idle worker
#                    hit by a process-group signal must not die and break the pool)
_watching = None  # the parent pid the watchdog thread of this worker process watches


def _on_signal(signum, frame):
    global _signalled_at
    _signalled_at = time.time()


def _watch_parent(parent_pid: int, every: float = 0.5) -> None:
    """In a worker process: exit at once when the parent granchain process is gone (kill -9
    leaves no worker computing).  Polls os.getppid() in a daemon thread; the driver also checks
    between two advances, which covers a kernel holding the GIL."""
    global _watching
    if _watching == parent_pid:
        return
    _watching = parent_pid

    def loop():
        while True:
            _exit_if_orphaned(parent_pid)
            time.sleep(every)

    import threading
    threading.Thread(target=loop, name="granchain-parent-watch", daemon=True).start()


#: a worker writes how far its realization is at most this often (seconds) ...
PROGRESS_EVERY_S = 1.0
#: ... and a progress file older than this (seconds) is of a worker that stopped
PROGRESS_FRESH_S = 30.0


@dataclass(frozen=True)
class StateStore:
    """Where workers save the states of unfinished realizations (the checkpoint folder: on a
    file system all workers share, with Dask), how often (``interval`` seconds of wall time;
    0: only on a stop request), and what a worker watches: the stop file, its own SIGINT /
    SIGTERM (``signals``), its parent process (``parent_pid``)."""

    folder: str
    spec_hash: str
    interval: float
    parent_pid: Optional[int] = None
    signals: bool = False
    started: float = 0.0  # the run's start (time.time()): older signals are of another run
    accepted: tuple = ()  # further hashes a saved state may carry (Checkpoint.hashes)
    stop_name: str = "STOP"  # the stop file this run's workers look for (--join: its own)

    def in_process(self) -> "StateStore":
        return replace(self, parent_pid=None, signals=False)

    def in_workers(self, parent_pid: Optional[int]) -> "StateStore":
        return replace(self, parent_pid=parent_pid, signals=True)

    def path(self, i: int) -> Path:
        return Path(self.folder) / f"s{i:06d}.npz"

    def progress_path(self, i: int) -> Path:
        """Where realization i's worker writes the fraction of its steps it has reached."""
        return Path(self.folder) / f"t{i:06d}.progress"

    def reached(self, indices) -> float:
        """The fractions of their steps that the realizations ``indices`` have reached (their
        workers' progress files, written within the last PROGRESS_FRESH_S seconds; an older
        one is of a worker that stopped), summed: the part of the running realizations
        done, for the progress bar."""
        now, total = time.time(), 0.0
        for i in indices:
            p = self.progress_path(i)
            try:
                if now - p.stat().st_mtime > PROGRESS_FRESH_S:
                    continue
                total += min(max(float(p.read_text()), 0.0), 1.0)
            except (OSError, ValueError):  # none yet, or being replaced
                continue
        return total

    def worker(self):
        """Context for one task in a worker: signal handlers and the parent watchdog."""
        import contextlib
        import signal
        import threading

        @contextlib.contextmanager
        def ctx():
            global _handlers
            if (self.signals and not _handlers
                    and threading.current_thread() is threading.main_thread()):
                for s in (signal.SIGINT, signal.SIGTERM):  # kept after the task (loky kills its
                    signal.signal(s, _on_signal)           # workers with SIGKILL)
                _handlers = True
            if self.parent_pid is not None:
                _exit_if_orphaned(self.parent_pid)
                _watch_parent(self.parent_pid)
            yield self
        return ctx()

    def signalled(self) -> bool:
        return _signalled_at >= self.started

    def stop_requested(self) -> bool:
        _exit_if_orphaned(self.parent_pid)  # nobody would collect this realization
        return self.signalled() or os.path.exists(os.path.join(self.folder, self.stop_name))

    def realization(self, i: int) -> "RealizationState":
        return RealizationState(self, i)


class RealizationState:
    """realization.Resumable for realization i: its saved state file, the save clock, stops."""

    CHECK_STOP_EVERY = 0.2  # seconds between two looks at the stop file

    def __init__(self, store: StateStore, i: int):
        self.store, self.i = store, i
        self._last_save = time.monotonic()
        self._last_look = 0.0
        self._last_progress = 0.0
        self._stop = False

    def restore(self) -> Optional[dict]:
        p = self.store.path(self.i)
        if not p.exists():
            return None
        try:  # verified by the main process before dispatch; a failure now: start afresh
            return load_verified(p, "state", self.i, {self.store.spec_hash,
                                                      *self.store.accepted})
        except (BadPart, VersionMismatch):
            return None

    def stop_requested(self) -> bool:
        now = time.monotonic()
        if not self._stop and now - self._last_look >= self.CHECK_STOP_EVERY:
            self._last_look = now
            self._stop = self.store.stop_requested()
        return self._stop or self.store.signalled()

    def save_due(self) -> bool:
        iv = self.store.interval
        return iv > 0 and time.monotonic() - self._last_save >= iv

    def save(self, state: dict) -> None:
        save_verified(self.store.path(self.i), "state", self.i, self.store.spec_hash, state)
        self._last_save = time.monotonic()

    def reached(self, fraction: float) -> None:
        """Tell the progress bar how far this realization is (the fraction of its steps),
        at most every PROGRESS_EVERY_S seconds: a small file beside its saved state."""
        now = time.monotonic()
        if now - self._last_progress < PROGRESS_EVERY_S:
            return
        self._last_progress = now
        p = self.store.progress_path(self.i)
        tmp = p.with_name(f".{p.name}.{os.getpid()}")
        try:
            tmp.write_text(f"{fraction:.6f}")
            os.replace(tmp, p)
        except OSError:  # the bar only misses a step
            pass
