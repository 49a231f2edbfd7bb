"""Checkpoints and locks beside a run file: nothing finished is lost, nothing is redone, nothing
unverified is used.

For an output ``DIR/run.nc``:
- ``DIR/.run.nc.parts/``: one ``rNNNNNN.npz`` per finished realization, ``sNNNNNN.npz`` the
  saved integrator state of an unfinished one (see ensemble.run_realization), ``spec_hash``
  naming the realizations they belong to (first line: the realization hash new files carry;
  further lines: hashes of earlier files of the same realizations, still accepted),
  ``spec.yaml`` the resolved spec that runs, ``source.json`` (dt: auto) the spec it was run
  from and the pilot's attributes (merge.record_source); ``cNNNNNN.claim`` while a process
  computes a realization for ``--join``, ``cNNNNNN.claim.TOKEN.takeover`` where a dead claim
  was taken over (claims.py).  Every part and state is
  written to a temp file, fsynced and renamed (a killed process leaves only whole files) and
  carries ``_meta``: its realization, the spec hash, the granchain version and a sha256 of its
  arrays.  A file that is unreadable, fails its checksum, or names another realization or spec
  is *bad*: reported, moved to ``bad/`` and recomputed, never used.  A file written by another
  granchain version is refused (``VersionMismatch``) unless forced: mixing two codes'
  realizations in one ensemble would be silent corruption.  When every realization is there,
  the run file is assembled from the parts and the folder removed.
- ``DIR/.run.nc.parts/STOP``: present while a stop was requested (SIGINT/SIGTERM): workers
  save their state and return (states.py: the saved states, the workers' progress files
  ``tNNNNNN.progress``, what a worker watches).
- ``DIR/.run.nc.lock``: an advisory lock (``flock``) held while a process works on the run;
  a second process finds it taken and stops (or waits).
"""

from __future__ import annotations

import errno
import fcntl
import os
import shutil
import signal
import threading
import time
import zipfile
from pathlib import Path
from typing import Optional

import numpy as np

from ..interface.errors import GranchainError
from .files import (BadPart, VersionMismatch, atomic_write, load_verified,  # noqa: F401
                    remove_stale_temps, save_verified)
from ..interface.names import EXIT_BAD_INPUT, EXIT_BUSY
from .states import (ORPHAN_EXIT, PROGRESS_EVERY_S, PROGRESS_FRESH_S,  # noqa: F401
                     RealizationState, StateStore)

class CheckpointMismatch(GranchainError, RuntimeError):
    """The checkpoint beside an output belongs to a different spec."""

    exit_code = EXIT_BAD_INPUT


class OutputBusy(GranchainError, RuntimeError):
    """Another process holds the lock of this output."""

    exit_code = EXIT_BUSY


def parts_folder(output: Path) -> Path:
    return output.parent / f".{output.name}.parts"


def lock_path(output: Path) -> Path:
    return output.parent / f".{output.name}.lock"


class Checkpoint:
    """The finished realizations of one run (one verified file each) and the saved states of
    unfinished ones."""

    STOP = "STOP"

    def __init__(self, output: str | Path, spec_hash: str, discard_other_versions: bool = False,
                 accepted=()):
        self.output = Path(output)
        self.folder = parts_folder(self.output)
        self.spec_hash = spec_hash  # what the files this process writes carry
        self.accepted = {spec_hash, *accepted}  # what a folder and its files may carry
        self.discard_other_versions = discard_other_versions
        self.bad: list[tuple[Path, str]] = []  # (file moved aside, why), from scan()

    def stored_hashes(self) -> list[str]:
        """The lines of the folder's ``spec_hash`` ([] where there is none)."""
        try:
            return (self.folder / "spec_hash").read_text().split()
        except OSError:
            return []

    def stored_hash(self) -> Optional[str]:
        h = self.stored_hashes()
        return h[0] if h else None

    def stored_count(self) -> Optional[int]:
        """ensemble.realizations of the spec the folder was made for (its spec.yaml)."""
        import yaml

        try:
            return int(yaml.safe_load((self.folder / "spec.yaml").read_text())["ensemble"]
                       ["realizations"])
        except (OSError, ValueError, KeyError, TypeError, yaml.YAMLError):
            return None

    def matches(self) -> bool:
        """The folder belongs to these realizations (any of its hashes is accepted)."""
        return bool(self.accepted & set(self.stored_hashes()))

    def hashes(self) -> set[str]:
        """What a part or state of this folder may carry: the accepted hashes and, where the
        folder matches, every hash it lists."""
        return self.accepted | (set(self.stored_hashes()) if self.matches() else set())

    def open(self, force: bool = False, spec_yaml: Optional[str] = None,
             exclusive: bool = True) -> "Checkpoint":
        """Create the folder, or check an existing one is of this spec (``force``: wipe it).

        ``spec_yaml``: the resolved spec that runs, kept beside the parts so that a partial
        ensemble can be analyzed before the run is complete (``granchain analyze``).
        ``exclusive`` (the caller holds the output's lock alone): leftover temp files of killed
        writers and a stop request are removed; not so for processes that --join.
        """
        keep = []
        if self.folder.exists():  # (one without spec_hash: being made by a joined process)
            if self.stored_hashes() and not self.matches():
                if not force:
                    raise CheckpointMismatch(
                        f"checkpoint '{self.folder}' was made from a different spec; "
                        f"pass --force to discard it, or choose another -o PATH")
                shutil.rmtree(self.folder)
            else:
                keep = [h for h in self.stored_hashes() if h != self.spec_hash]
        self.folder.mkdir(parents=True, exist_ok=True)
        if exclusive:
            remove_stale_temps(self.folder)
            self.clear_stop()
        lines = "".join(f"{h}\n" for h in [self.spec_hash, *dict.fromkeys(keep)])
        atomic_write(self.folder / "spec_hash", lambda t: Path(t).write_text(lines))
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
        if not self.folder.is_dir() or not self.matches():
            return good
        hashes = self.hashes()
        for kind, prefix, where in (("part", "r", self._part), ("state", "s", self.state_path)):
            for i in sorted(self._indices(prefix)):
                try:
                    load_verified(where(i), kind, i, hashes)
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

    def present(self) -> set[int]:
        """The realizations with a part file, unverified (a cheap look: --join polls it)."""
        return self._indices("r") if self.folder.is_dir() else set()

    def load(self, i: int) -> dict:
        """Realization i's part, verified (BadPart, VersionMismatch)."""
        return load_verified(self._part(i), "part", i, self.hashes())

    # -- stop requests (SIGINT/SIGTERM): a file, seen by every worker, local or on Dask ------
    def request_stop(self, name: str = STOP) -> None:
        try:
            (self.folder / name).touch()
        except OSError:
            pass

    def clear_stop(self, name: str = STOP) -> None:
        try:
            (self.folder / name).unlink()
        except FileNotFoundError:
            pass

    def remove(self, keep=()) -> None:
        """Remove the folder; ``keep``: realizations whose parts stay (with the folder's
        identity), e.g. those beyond a lowered ensemble.realizations: nothing is lost."""
        keep = set(keep) & self.present()
        if not keep:
            shutil.rmtree(self.folder, ignore_errors=True)
            return
        for p in self.folder.iterdir():
            gone = p.name[:1] in "rsct" and p.name[1:7].isdigit() and int(p.name[1:7]) not in keep
            if gone or p.name.startswith(self.STOP) or p.name.startswith(".clock"):
                try:
                    p.unlink()
                except OSError:
                    pass


class OutputLock:
    """``with OutputLock(path, wait=False):`` holds the output's lock or raises OutputBusy."""

    def __init__(self, output: str | Path, wait: bool = False, shared: bool = False):
        self.path = lock_path(Path(output))
        self.wait = wait
        self.shared = shared  # --join: held by every process computing, waited for
        self._fd = None

    def __enter__(self) -> "OutputLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_SH if self.shared else
                        fcntl.LOCK_EX | (0 if self.wait else fcntl.LOCK_NB))
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                try:
                    holder = self.path.read_text().strip() or "joined, --join"
                except OSError:
                    holder = "?"
                raise OutputBusy(f"another granchain process ({holder}) is working on "
                                 f"'{self.path.parent / self.path.name[1:-5]}'; "
                                 f"rerun later, or pass --wait") from None
            raise
        if not self.shared:
            os.ftruncate(fd, 0)
            os.write(fd, f"pid {os.getpid()}".encode())
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            if not self.shared:
                os.ftruncate(self._fd, 0)
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None


# -- signals in the main process ----------------------------------------------------------------

class OnSignals:
    """While active (in the main thread), SIGINT and SIGTERM call ``_handler`` instead of
    killing the process; the previous handlers come back on exit, so these nest."""

    def __enter__(self):
        self._old = {}
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)

    def _handler(self, signum, frame):
        raise NotImplementedError


class StopOnSignals(OnSignals):
    """While realizations run: a signal sets ``requested`` and calls ``on_stop`` (which tells
    the workers: they save their states and return); a second SIGINT raises KeyboardInterrupt
    as usual."""

    def __init__(self, on_stop=None):
        self.requested = None
        self.on_stop = on_stop

    def _handler(self, signum, frame):
        if self.requested is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.requested = signal.Signals(signum).name
        if self.on_stop is not None:
            self.on_stop()


class RaiseOnSignals(OnSignals):
    """Outside the computation (dt pilots, scanning, assembly): a signal raises Interrupted at
    once (a half-written file is removed; parts are kept), so the exit code is 5 there too.
    executor.execute's StopOnSignals takes over while realizations run."""

    def _handler(self, signum, frame):
        from .outcome import Interrupted

        raise Interrupted(f"stopped by {signal.Signals(signum).name} (finished realizations are "
                          f"kept); run the same command again to resume")
