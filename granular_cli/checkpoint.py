"""Checkpoints and locks beside a run file: nothing finished is lost, nothing is redone.

For an output ``DIR/run.nc``:
- ``DIR/.run.nc.parts/``: one ``rNNNNNN.npz`` per finished realization (written to a temp
  file and renamed, so a killed process leaves only whole parts), and ``spec_hash`` naming the
  spec they belong to.  When every realization is there, the run file is assembled from them
  (atomically) and the folder removed.
- ``DIR/.run.nc.lock``: an advisory lock (``flock``) held while a process works on the run;
  a second process finds it taken and stops (or waits).
"""

from __future__ import annotations

import errno
import fcntl
import os
import shutil
import tempfile
from pathlib import Path
from typing import Optional

import numpy as np


class CheckpointMismatch(RuntimeError):
    """The checkpoint beside an output belongs to a different spec."""


class OutputBusy(RuntimeError):
    """Another process holds the lock of this output."""


def parts_folder(output: Path) -> Path:
    return output.parent / f".{output.name}.parts"


def lock_path(output: Path) -> Path:
    return output.parent / f".{output.name}.lock"


class Checkpoint:
    """The finished realizations of one run, saved one file each."""

    def __init__(self, output: str | Path, spec_hash: str):
        self.output = Path(output)
        self.folder = parts_folder(self.output)
        self.spec_hash = spec_hash

    def stored_hash(self) -> Optional[str]:
        try:
            return (self.folder / "spec_hash").read_text().strip()
        except OSError:
            return None

    def open(self, force: bool = False, spec_yaml: Optional[str] = None) -> "Checkpoint":
        """Create the folder, or check an existing one is of this spec (``force``: wipe it).

        ``spec_yaml``: the resolved spec that runs, kept beside the parts so that a partial
        ensemble can be analyzed before the run is complete (``granchain analyze``).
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
        (self.folder / "spec_hash").write_text(self.spec_hash + "\n")
        if spec_yaml is not None:
            (self.folder / "spec.yaml").write_text(spec_yaml)
        return self

    def _part(self, i: int) -> Path:
        return self.folder / f"r{i:06d}.npz"

    def done(self) -> set[int]:
        """Indices of the saved realizations (of this spec; none if the hash differs)."""
        if not self.folder.is_dir() or self.stored_hash() != self.spec_hash:
            return set()
        return {int(p.stem[1:]) for p in self.folder.glob("r*.npz")}

    def save(self, i: int, result: dict) -> None:
        fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=f".r{i:06d}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **result)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self._part(i))
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    def load(self, i: int) -> dict:
        with np.load(self._part(i)) as z:
            return {k: z[k] for k in z.files}

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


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
