"""Checkpoints and locks beside a run file: nothing finished is lost, nothing is redone, nothing
unverified is used.

For an output ``DIR/run.nc``:
- ``DIR/.run.nc.parts/``: one ``rNNNNNN.npz`` per finished realization, ``sNNNNNN.npz`` the
  saved integrator state of an unfinished one (see ensemble.run_realization), ``spec_hash``
  naming the spec they belong to, ``spec.yaml`` the resolved spec that runs.  Every file is
  written to a temp file, fsynced and renamed (a killed process leaves only whole files) and
  carries ``_meta``: its realization, the spec hash, the granchain version and a sha256 of its
  arrays.  A file that is unreadable, fails its checksum, or names another realization or spec
  is *bad*: reported, moved to ``bad/`` and recomputed, never used.  A file written by another
  granchain version is refused (``VersionMismatch``) unless forced: mixing two codes'
  realizations in one ensemble would be silent corruption.  When every realization is there,
  the run file is assembled from the parts and the folder removed.
- ``DIR/.run.nc.parts/STOP``: present while a stop was requested (SIGINT/SIGTERM): workers
  save their state and return.
- ``DIR/.run.nc.lock``: an advisory lock (``flock``) held while a process works on the run;
  a second process finds it taken and stops (or waits).
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import shutil
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from ._version import __version__


class CheckpointMismatch(RuntimeError):
    """The checkpoint beside an output belongs to a different spec."""


class VersionMismatch(RuntimeError):
    """A checkpoint file was written by another granchain version."""


class OutputBusy(RuntimeError):
    """Another process holds the lock of this output."""


class BadPart(ValueError):
    """A checkpoint file that cannot be used; ``str`` says why (one line)."""


def parts_folder(output: Path) -> Path:
    return output.parent / f".{output.name}.parts"


def lock_path(output: Path) -> Path:
    return output.parent / f".{output.name}.lock"


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _read_umask() -> int:
    umask = os.umask(0)  # read once, at import: os.umask is process-wide, not thread-safe
    os.umask(umask)
    return umask


_UMASK = _read_umask()


def atomic_write(path: str | Path, write: Callable[[str], None], mode: Optional[int] = None
                 ) -> Path:
    """Write a file atomically: ``write(tmp)`` fills a temp file in the same folder, which is
    fsynced, given ``mode`` (default: 0666 less the umask, as any other output) and renamed
    onto ``path``.  A killed writer leaves only ``.NAME.*.tmp``, removed by
    ``remove_stale_temps``; an error removes the temp file and propagates."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        if mode is None:
            mode = 0o666 & ~_UMASK
        os.chmod(tmp, mode)
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    _fsync_dir(p.parent)
    return p


def remove_stale_temps(folder: Path, stem: str = "") -> list[Path]:
    """Remove the temp files (``.STEM*.tmp``) that killed writers left in ``folder``.  Call it
    only while holding the output's lock (no live writer then)."""
    import re

    gone = []
    if not folder.is_dir():
        return gone
    # exactly what atomic_write's mkstemp makes: .STEM.<8 characters>.tmp (with a stem: not the
    # temps of another output whose name starts with this one)
    pattern = re.compile(rf"^\.{re.escape(stem)}\.[A-Za-z0-9_]{{8}}\.tmp$" if stem
                         else r"^\..+\.tmp$")
    for t in folder.iterdir():
        if not pattern.match(t.name):
            continue
        try:
            t.unlink()
            gone.append(t)
        except OSError:
            pass
    return gone


def array_checksum(arrays: dict) -> str:
    """sha256 over the arrays in key order: name, dtype, shape and bytes of each."""
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(k.encode())
        h.update(a.dtype.str.encode())
        h.update(repr(a.shape).encode())
        h.update(memoryview(a).cast("B") if a.size else b"")
    return h.hexdigest()


@dataclass(frozen=True)
class Meta:
    kind: str  # "part" (a finished realization) or "state" (an unfinished one)
    realization: int
    spec_hash: str
    version: str
    checksum: str


def _read_meta(z) -> Meta:
    if "_meta" not in z.files:
        raise BadPart("no verification record (written before granchain 0.2)")
    try:
        d = json.loads(str(z["_meta"][()]))
        return Meta(d["kind"], int(d["realization"]), d["spec_hash"], d["version"],
                    d["checksum"])
    except (ValueError, KeyError, TypeError) as exc:
        raise BadPart(f"unreadable verification record ({exc})") from None


def save_verified(path: Path, kind: str, realization: int, spec_hash: str,
                  arrays: dict) -> None:
    """Write ``arrays`` with their verification record (atomic; the permissions of any other
    output: 0666 less the umask)."""
    meta = {"kind": kind, "realization": int(realization), "spec_hash": spec_hash,
            "version": __version__, "checksum": array_checksum(arrays)}

    def write(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, **arrays, _meta=np.array(json.dumps(meta)))
    atomic_write(path, write)


def load_verified(path: Path, kind: str, realization: int, spec_hash: str) -> dict:
    """The arrays of a checkpoint file, verified.  Raises BadPart (one line: why) or
    VersionMismatch."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = _read_meta(z)
            arrays = {k: z[k] for k in z.files if k != "_meta"}
    except BadPart:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise BadPart(f"unreadable ({type(exc).__name__}: {why})") from None
    if meta.kind != kind or meta.realization != realization:
        raise BadPart(f"holds {meta.kind} {meta.realization}, not {kind} {realization}")
    if meta.spec_hash != spec_hash:
        raise BadPart("belongs to another spec")
    if array_checksum(arrays) != meta.checksum:
        raise BadPart("fails its checksum")
    if meta.version != __version__:
        raise VersionMismatch(
            f"checkpoint file '{path}' was written by granchain {meta.version}, this is "
            f"granchain {__version__}; mixing two versions' realizations in one ensemble is "
            f"refused: pass --force to discard the checkpoint, or use granchain {meta.version}")
    return arrays


class Checkpoint:
    """The finished realizations of one run (one verified file each) and the saved states of
    unfinished ones."""

    STOP = "STOP"

    def __init__(self, output: str | Path, spec_hash: str, discard_other_versions: bool = False):
        self.output = Path(output)
        self.folder = parts_folder(self.output)
        self.spec_hash = spec_hash
        self.discard_other_versions = discard_other_versions
        self.bad: list[tuple[Path, str]] = []  # (file moved aside, why), from scan()

    def stored_hash(self) -> Optional[str]:
        try:
            return (self.folder / "spec_hash").read_text().strip()
        except OSError:
            return None

    def open(self, force: bool = False, spec_yaml: Optional[str] = None) -> "Checkpoint":
        """Create the folder, or check an existing one is of this spec (``force``: wipe it).

        ``spec_yaml``: the resolved spec that runs, kept beside the parts so that a partial
        ensemble can be analyzed before the run is complete (``granchain analyze``).
        Leftover temp files of killed writers are removed (the caller holds the lock).
        """
        if self.folder.exists():
            h = self.stored_hash()
            if h != self.spec_hash:
                if not force:
                    raise CheckpointMismatch(
                        f"checkpoint '{self.folder}' was made from a different spec; "
                        f"pass --force to discard it, or choose another -o PATH")
                shutil.rmtree(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        remove_stale_temps(self.folder)
        self.clear_stop()
        atomic_write(self.folder / "spec_hash", lambda t: Path(t).write_text(self.spec_hash + "\n"))
        if spec_yaml is not None:
            atomic_write(self.folder / "spec.yaml", lambda t: Path(t).write_text(spec_yaml))
        return self

    def _part(self, i: int) -> Path:
        return self.folder / f"r{i:06d}.npz"

    def state_path(self, i: int) -> Path:
        return self.folder / f"s{i:06d}.npz"

    def _indices(self, prefix: str) -> set[int]:
        out = set()
        for p in self.folder.glob(f"{prefix}*.npz"):
            try:
                out.add(int(p.stem[1:]))
            except ValueError:
                pass
        return out

    def done(self) -> set[int]:
        """Indices of the saved parts (of this spec; none if the hash differs), unverified."""
        if not self.folder.is_dir() or self.stored_hash() != self.spec_hash:
            return set()
        return self._indices("r")

    def scan(self, move_bad: bool = True) -> set[int]:
        """Verify every part and saved state (one file at a time: bounded memory); return the
        indices of the good parts.

        Bad files are moved to ``bad/`` (``move_bad``; else left where they are) and listed in
        ``self.bad`` as (path, why).  A file
        of another granchain version raises VersionMismatch, or (``discard_other_versions``,
        i.e. --force) is set aside like a bad one.
        """
        good = set()
        self.bad = []
        self.bad_states: set[int] = set()
        if not self.folder.is_dir() or self.stored_hash() != self.spec_hash:
            return good
        for kind, prefix, where in (("part", "r", self._part), ("state", "s", self.state_path)):
            for i in sorted(self._indices(prefix)):
                try:
                    load_verified(where(i), kind, i, self.spec_hash)
                except VersionMismatch:
                    if not self.discard_other_versions:
                        raise
                    self.bad.append((self._aside(where(i), move_bad),
                                     "written by another granchain version (--force)"))
                    if kind == "state":
                        self.bad_states.add(i)
                except BadPart as exc:
                    self.bad.append((self._aside(where(i), move_bad), str(exc)))
                    if kind == "state":
                        self.bad_states.add(i)
                else:
                    if kind == "part":
                        good.add(i)
        return good

    def _aside(self, path: Path, move: bool) -> Path:
        return self.set_aside(path) if move else path

    def set_aside(self, path: Path) -> Path:
        """Move a bad file to ``bad/`` (never deleted: it may help to see what went wrong)."""
        dest_dir = self.folder / "bad"
        dest_dir.mkdir(exist_ok=True)
        dest = dest_dir / f"{path.name}.{time.strftime('%Y%m%dT%H%M%S')}.{os.getpid()}"
        try:
            os.replace(path, dest)
        except FileNotFoundError:
            return path
        return dest

    def save(self, i: int, result: dict) -> None:
        """Save realization i's result, then drop its saved state (no longer needed)."""
        save_verified(self._part(i), "part", i, self.spec_hash, result)
        try:
            self.state_path(i).unlink()
        except FileNotFoundError:
            pass

    def load(self, i: int) -> dict:
        """Realization i's result, verified (BadPart, VersionMismatch)."""
        return load_verified(self._part(i), "part", i, self.spec_hash)

    def members(self, i: int, names) -> dict:
        """The arrays ``names`` of realization i's part that it holds, in one opening (each
        read alone: the zip CRC guards it)."""
        try:
            with np.load(self._part(i), allow_pickle=False) as z:
                return {n: z[n] for n in names if n in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise BadPart(f"'{self._part(i)}' became unreadable ({type(exc).__name__})") from None

    def member(self, i: int, name: str) -> np.ndarray:
        """One array of realization i's part (KeyError if it has none of that name)."""
        return self.members(i, [name])[name]

    def states(self) -> set[int]:
        return self._indices("s") if self.folder.is_dir() else set()

    # -- stop requests (SIGINT/SIGTERM): a file, seen by every worker, local or on Dask ------
    @property
    def stop_file(self) -> Path:
        return self.folder / self.STOP

    def request_stop(self) -> None:
        try:
            self.stop_file.touch()
        except OSError:
            pass

    def clear_stop(self) -> None:
        try:
            self.stop_file.unlink()
        except FileNotFoundError:
            pass

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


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
            if os.getppid() != parent_pid:
                os._exit(70)
            time.sleep(every)

    import threading
    threading.Thread(target=loop, name="granchain-parent-watch", daemon=True).start()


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

    def in_process(self) -> "StateStore":
        return StateStore(self.folder, self.spec_hash, self.interval, started=self.started)

    def in_workers(self, parent_pid: Optional[int]) -> "StateStore":
        return StateStore(self.folder, self.spec_hash, self.interval, parent_pid, True,
                          self.started)

    def path(self, i: int) -> Path:
        return Path(self.folder) / f"s{i:06d}.npz"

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
                if os.getppid() != self.parent_pid:
                    os._exit(70)
                _watch_parent(self.parent_pid)
            yield self
        return ctx()

    def signalled(self) -> bool:
        return _signalled_at >= self.started

    def stop_requested(self) -> bool:
        if self.parent_pid is not None and os.getppid() != self.parent_pid:
            os._exit(70)  # the parent is gone: nobody will collect this realization
        return self.signalled() or os.path.exists(os.path.join(self.folder, Checkpoint.STOP))

    def realization(self, i: int) -> "RealizationState":
        return RealizationState(self, i)


class RealizationState:
    """ensemble.Resumable for realization i: its saved state file, the save clock, stops."""

    CHECK_STOP_EVERY = 0.2  # seconds between two looks at the stop file

    def __init__(self, store: StateStore, i: int):
        self.store, self.i = store, i
        self._last_save = time.monotonic()
        self._last_look = 0.0
        self._stop = False

    def restore(self) -> Optional[dict]:
        p = self.store.path(self.i)
        if not p.exists():
            return None
        try:  # verified by the main process before dispatch; a failure now: start afresh
            return load_verified(p, "state", self.i, self.store.spec_hash)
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


class OutputLock:
    """``with OutputLock(path, wait=False):`` holds the output's lock or raises OutputBusy."""

    def __init__(self, output: str | Path, wait: bool = False):
        self.path = lock_path(Path(output))
        self.wait = wait
        self._fd = None

    def __enter__(self) -> "OutputLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if self.wait else fcntl.LOCK_NB))
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                try:
                    holder = self.path.read_text().strip()
                except OSError:
                    holder = "?"
                raise OutputBusy(f"another granchain process ({holder}) is working on "
                                 f"'{self.path.parent / self.path.name[1:-5]}'; "
                                 f"rerun later, or pass --wait") from None
            raise
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()}".encode())
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.ftruncate(self._fd, 0)
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None
