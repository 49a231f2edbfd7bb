"""Files that are whole or absent, and verified before use: the one atomic-write helper
(temp file, fsync, rename), the removal of temp files a killed process left, and ``.npz`` files
carrying their own metadata and checksum (a checkpoint's parts and states)."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .._version import __version__
from ..interface.errors import GranchainError
from ..interface.names import EXIT_BAD_INPUT


class VersionMismatch(GranchainError, RuntimeError):
    """A checkpoint file was written by another granchain version."""

    exit_code = EXIT_BAD_INPUT


class BadPart(ValueError):
    """A checkpoint file that cannot be used; ``str`` says why (one line)."""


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


def load_verified(path: Path, kind: str, realization: int, spec_hash) -> dict:
    """The arrays of a checkpoint file, verified.  ``spec_hash``: the hash it must carry, or a
    set of hashes it may carry (a realization hash and the hashes of earlier files of the same
    realizations).  Raises BadPart (one line: why) or VersionMismatch."""
    accepted = {spec_hash} if isinstance(spec_hash, str) else set(spec_hash)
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
    if meta.spec_hash not in accepted:
        raise BadPart("belongs to another spec")
    if array_checksum(arrays) != meta.checksum:
        raise BadPart("fails its checksum")
    if meta.version != __version__:
        raise VersionMismatch(
            f"checkpoint file '{path}' was written by granchain {meta.version}, this is "
            f"granchain {__version__}; mixing two versions' realizations in one ensemble is "
            f"refused: pass --force to discard the checkpoint, or use granchain {meta.version}")
    return arrays


def folder_problem(path) -> Optional[str]:
    """Why no file can be written in the folder of ``path`` (one line, naming the folder), or
    None.  Nothing is left behind: folders made to find out are removed again (the run makes
    them when it writes)."""
    folder = Path(path).parent
    missing = []
    here = folder
    while not here.exists() and here != here.parent:
        missing.append(here)
        here = here.parent
    if not here.is_dir():
        return f"output folder '{folder}' cannot be made: a file of that name is in the way"
    made = []
    try:
        for d in reversed(missing):
            d.mkdir()
            made.append(d)
    except OSError as exc:
        return f"output folder '{folder}' cannot be made ({exc.strerror or exc})"
    finally:
        for d in reversed(made):
            try:
                d.rmdir()
            except OSError:
                pass
    if not os.access(here if missing else folder, os.W_OK | os.X_OK):
        return f"output folder '{folder}' is not writable"
    return None

