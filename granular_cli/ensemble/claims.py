"""Claims: which process computes which realization when several work on one output together
(``granchain run --join``), on one machine or on many sharing a file system.

A process claims realization i before computing it by creating ``cNNNNNN.claim`` in the
checkpoint folder with O_CREAT|O_EXCL (atomic on a local file system and on NFS v3/v4): the
claim names its host (host name, boot id and pid namespace), its pid, the pid's start time and
a random token.  While it computes, the process renews the claim's mtime every ``RENEW_S``
seconds (a daemon thread) and removes the claim when the part is saved or its state is saved
on a stop.  A claim is dead, and may be taken over, when

- it was made on this host and its process is gone (or the pid now belongs to a process that
  started later): at once;
- it was made on another host and its mtime is older than ``LEASE_S`` on the file server's
  clock (a file this process touches in the same folder gives that clock: no clock skew
  between hosts enters).

``LEASE_S`` = 10 x ``RENEW_S`` = 100 s.  A live claimant renews at least every 10 s once its
current stretch of at most 1000 steps (``BLOWUP_CHECK_STEPS``) returns the interpreter to the
renewal thread: seconds at N = 10^6 without the window.  NFS clients cache attributes for up
to 60 s (``acregmax``), but opening a file revalidates them (close-to-open), as ``age`` does;
ten missed renewals are left as margin for a loaded server or a stalled host.  A claimant
stalled longer than the lease is taken over: the realization is then computed twice, with
the same numbers (realization i depends only on the spec and i), and saved atomically: the
result is the same either way.

Taking a dead claim over is itself exclusive: the taker first creates
``cNNNNNN.claim.TOKEN.takeover`` with O_EXCL for the dead claim's token (one process wins per
dead claim), then removes the dead claim and claims the realization afresh.  The removal
renames whatever claim file is there aside in one step and compares it there with the one
judged dead (inode and mtime): a claim made or renewed since the taker looked (the dead
claimant finished and released and a third process claimed, or a stalled claimant renewed)
is put back, not removed — unless yet another process claimed in the instant between the two
steps, when that claim holds the realization and it is computed twice, with the same
numbers.
"""

from __future__ import annotations

import json
import os
import secrets
import socket
import threading
import time
from pathlib import Path
from typing import Optional

RENEW_S = 10.0  # seconds between two renewals of a claim's mtime
LEASE_S = 10 * RENEW_S  # a claim of another host older than this is dead


def _read(path: str) -> str:
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError:
        return ""


def host_id() -> str:
    """This host and pid namespace: the host name, the kernel's boot id and the pid namespace
    (two containers on one kernel do not see each other's pids)."""
    try:
        ns = os.stat("/proc/self/ns/pid").st_ino
    except OSError:
        ns = 0
    return f"{socket.gethostname()}/{_read('/proc/sys/kernel/random/boot_id')}/{ns}"


def start_time(pid: int) -> Optional[str]:
    """The start time of process ``pid`` (clock ticks since boot, /proc), None if unknown."""
    stat = _read(f"/proc/{pid}/stat")
    try:
        return stat.rsplit(")", 1)[1].split()[19]
    except IndexError:
        return None


def pid_alive(pid: int, started: Optional[str]) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    now = start_time(pid)
    return started is None or now is None or now == started


def _token(claim: dict) -> str:
    """A claim's token; for an empty one (its owner died writing it), one from its mtime."""
    return claim.get("token") or f"empty{int(claim['mtime'])}"


def _put_back(aside: Path, path: Path) -> None:
    """Move a claim file moved aside back to ``path``, unless a claim was made there since
    (then that one holds the realization, which may be computed twice, with the same
    numbers); a file system without hard links gets it back by a rename."""
    try:
        os.link(aside, path)
    except FileExistsError:
        pass
    except OSError:
        try:
            os.rename(aside, path)
        except OSError:
            pass
        return
    aside.unlink(missing_ok=True)


class Claims:
    """The claims of one process in one checkpoint folder."""

    def __init__(self, folder: Path, lease: float = LEASE_S, renew: float = RENEW_S):
        self.folder = Path(folder)
        self.lease, self.renew_every = lease, renew
        self.host = host_id()
        self.pid = os.getpid()
        self.started = start_time(self.pid)
        self.mine: dict[int, str] = {}  # realization -> token
        self._lock = threading.Lock()
        self._thread = None
        self._clock = self.folder / f".clock.{socket.gethostname()}.{self.pid}"

    def path(self, i: int) -> Path:
        return self.folder / f"c{i:06d}.claim"

    # -- looking -------------------------------------------------------------------------------
    def now(self) -> float:
        """The file server's clock: the mtime of a file touched now (this host's clock where
        it cannot be touched)."""
        try:
            self._clock.touch()
            return self._clock.stat().st_mtime
        except OSError:
            return time.time()

    def holder(self, i: int) -> Optional[dict]:
        """The claim on realization i (its owner's fields and the file's ``mtime`` and
        ``ino``; only these two for an empty or unreadable one), None if none."""
        return self._read_claim(self.path(i))

    @staticmethod
    def _read_claim(path: Path) -> Optional[dict]:
        try:
            fd = os.open(path, os.O_RDONLY)
        except FileNotFoundError:
            return None
        except OSError:  # there but unreadable (another user's umask, a stale NFS handle)
            try:
                st = os.stat(path)
                return {"mtime": st.st_mtime, "ino": st.st_ino}
            except FileNotFoundError:
                return None
            except OSError:  # cannot even be looked at: taken as alive, never taken over
                return {"mtime": float("inf")}
        try:
            text = os.read(fd, 4096).decode(errors="replace")
            st = os.fstat(fd)
        finally:
            os.close(fd)
        try:
            d = json.loads(text)
        except ValueError:
            d = {}
        d = d if isinstance(d, dict) else {}
        d["mtime"], d["ino"] = st.st_mtime, st.st_ino
        return d

    def alive(self, claim: dict, now: Optional[float] = None) -> bool:
        """Is the process of this claim (holder()) still computing?"""
        if claim.get("host") == self.host and isinstance(claim.get("pid"), int):
            return pid_alive(claim["pid"], claim.get("started"))
        now = self.now() if now is None else now
        return now - claim["mtime"] < self.lease

    def claimable(self, i: int, now: Optional[float] = None) -> bool:
        c = self.holder(i)
        return c is None or not self.alive(c, now)

    # -- claiming ------------------------------------------------------------------------------
    def claim(self, i: int) -> bool:
        """Claim realization i (taking a dead claim over); False if another process holds it
        or the folder is gone (the run was finished meanwhile)."""
        if self._create(i):
            return True
        c = self.holder(i)
        if c is None:  # released meanwhile
            return self._create(i)
        if self.alive(c):
            return False
        token = _token(c)
        try:
            fd = os.open(self.folder / f"{self.path(i).name}.{token}.takeover",
                         os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except OSError:  # another process takes this one over
            return False
        os.close(fd)
        if not self._remove_dead(i, c, token):
            return False
        return self._create(i)

    def _remove_dead(self, i: int, dead: dict, token: str) -> bool:
        """Remove the claim file on realization i judged dead (``dead``, holder()'s) but not a
        claim made or renewed since: the file there is moved aside in one step and compared
        there (its inode and mtime); another one is put back (and the takeover marker removed,
        so that it can be taken over should it die) unless a claim was made in between.
        False where a claim made since holds i."""
        aside = self.folder / f"{self.path(i).name}.{token}.dead"
        try:
            os.rename(self.path(i), aside)
        except FileNotFoundError:  # removed meanwhile, or a retried NFS rename that did it
            if not aside.exists():
                return True
        try:
            st = os.stat(aside)
            same = (st.st_ino, st.st_mtime) == (dead.get("ino"), dead["mtime"])
        except OSError:
            same = False
        if same:
            aside.unlink(missing_ok=True)
            return True
        _put_back(aside, self.path(i))
        (self.folder / f"{self.path(i).name}.{token}.takeover").unlink(missing_ok=True)
        return False

    def _create(self, i: int) -> bool:
        token = secrets.token_hex(8)
        try:
            fd = os.open(self.path(i), os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except (FileExistsError, FileNotFoundError):
            return False
        try:
            os.write(fd, json.dumps({"host": self.host, "pid": self.pid, "started": self.started,
                                     "token": token}).encode())
        finally:
            os.close(fd)
        with self._lock:
            self.mine[i] = token
        self._start_renewing()
        return True

    def release(self, i: int) -> None:
        """Remove our claim on realization i (not another process's that took it over)."""
        with self._lock:
            token = self.mine.pop(i, None)
        c = self.holder(i)
        if token is not None and c is not None and c.get("token") == token:
            try:
                self.path(i).unlink()
            except FileNotFoundError:
                pass

    def release_all(self) -> None:
        for i in list(self.mine):
            self.release(i)
        try:
            self._clock.unlink()
        except OSError:
            pass

    def renew(self) -> None:
        with self._lock:
            held = list(self.mine)
        for i in held:
            try:
                os.utime(self.path(i))
            except OSError:
                pass

    def _start_renewing(self) -> None:
        if self._thread is not None:
            return

        def loop():
            while True:
                time.sleep(self.renew_every)
                self.renew()

        self._thread = threading.Thread(target=loop, name="granchain-claims", daemon=True)
        self._thread.start()
