"""What a run comes to: its result (RunResult, with the summary and warning lines the CLI
prints) and the ways it can fail, each carrying the CLI's exit code."""

from __future__ import annotations

import errno
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from ..interface.errors import GranchainError
from ..interface.names import EXIT_INTERRUPTED, EXIT_RUN_FAILED, EXIT_STORAGE
from ..physics.laws import with_runaway


class RunFailure(GranchainError, RuntimeError):
    """The run stopped (e.g. --strict and an energy error over tolerance); one-line message."""

    exit_code = EXIT_RUN_FAILED


class Interrupted(GranchainError, RuntimeError):
    """SIGINT/SIGTERM: finished realizations are kept; rerunning the command resumes."""

    exit_code = EXIT_INTERRUPTED


class StorageFailure(GranchainError, RuntimeError):
    """A file could not be written or read (disk full, I/O or permission error): one line
    naming the path and the cause; finished realizations are kept, a rerun resumes."""

    exit_code = EXIT_STORAGE


def storage_failure(exc: BaseException, path, folder=None) -> StorageFailure:
    where = getattr(exc, "filename", None) or path
    cause = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
    if getattr(exc, "errno", None) == errno.ENOSPC:
        cause = "no space left on device"
    kept = (f"; finished realizations are kept in '{folder}'; fix it and run the same command "
            f"again to resume") if folder else "; fix it and run the same command again"
    return StorageFailure(f"cannot write '{where}': {cause}{kept}")


def plural(n: int, word: str) -> str:
    """'1 realization', '3 realizations'."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def shown(items, limit: int = 10) -> str:
    """A list for a message, cut after ``limit`` items with a count of the rest:
    '[0, 1, 2]'; 16 items: '[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, ... and 6 more]'."""
    items = list(items)
    head = ", ".join(str(i) for i in items[:limit])
    more = len(items) - limit
    return f"[{head}, ... and {more} more]" if more > 0 else f"[{head}]"


@dataclass(kw_only=True)
class RunResult:
    path: Path
    status: str  # "written" | "skipped" (an existing output of the same spec) | "joined"
    realizations: int
    wall_s: float
    max_energy_error: float = float("nan")
    dt: Optional[float] = None
    dt_auto: bool = False
    exceeded: tuple = ()  # realizations over integration.energy_tolerance
    tolerance: Optional[float] = None
    resumed: int = 0  # realizations taken from a checkpoint
    reused: int = 0  # realizations read back from the run file (an ensemble that grows)
    blown_up: tuple = ()  # (realization, time, error, dt to try) of realizations that blew up
    reached_wall: tuple = ()  # realizations whose energy reached a wall
    retried: tuple = ()  # realizations rerun with a smaller dt (integration.retries)
    warnings: tuple = ()
    computed: Optional[int] = None  # --join: the realizations this process computed
    computed_s: Optional[float] = None  # --join: the seconds this process spent on them
    walls_expected: bool = False  # output.walls: expected (energy is meant to reach them)
    model: str = "hertz"  # the contact law (an FPUT chain's blow-up may be its runaway)
    variables: tuple = ()  # the data variables of the file written

    def summary(self) -> str:
        took = f" in {self.computed_s:.1f} s" if self.computed_s is not None else ""
        here = (f"; {plural(self.computed, 'realization')} computed here{took} (--join)"
                if self.computed is not None else "")
        if self.status == "joined":
            return (f"{self.path}: {plural(self.computed, 'realization')} of "
                    f"{self.realizations} computed here{took} (--join); the run file was "
                    f"written by another process")
        if self.status == "skipped":
            return f"{self.path}: already complete for this spec, nothing to do"
        came = [f"{n} {where}" for n, where in ((self.reused, "reused from the run file"),
                                                (self.resumed, "from the checkpoint")) if n]
        resumed = f" ({', '.join(came)})" if came else ""
        s = (f"wrote {self.path}: {plural(self.realizations, 'realization')}{resumed} "
             f"in {self.wall_s:.1f} s, "
             f"dt {self.dt:g}{' (auto)' if self.dt_auto else ''}, "
             f"largest energy_error {self.max_energy_error:.2e}")
        if self.tolerance is not None:
            s += (f"; {len(self.exceeded)} realization(s) over energy_tolerance "
                  f"{self.tolerance:g}" + (f": {shown(self.exceeded)}" if self.exceeded
                                           else ""))
        if self.retried:
            s += (f"; {len(self.retried)} realization(s) rerun with a smaller dt: "
                  f"{shown(self.retried)}")
        if self.reached_wall and self.walls_expected:  # else the warning says it, once
            s += (f"; energy reached a wall in {len(self.reached_wall)} realization(s) "
                  f"(expected: output.walls)")
        if self.blown_up:
            s += f"; {len(self.blown_up)} realization(s) blew up"
        return s + here

    def warning_lines(self) -> list[str]:
        """One line per kind of trouble, printed on stderr even with -q: realizations over
        integration.energy_tolerance (also after their smaller-dt reruns), energy at a wall
        (unless output.walls: expected), blow-ups."""
        lines = []
        R = self.realizations
        if self.exceeded:
            again = sorted(set(self.exceeded) & set(self.retried))
            after = (f", {len(again)} of them also after rerunning with a smaller dt "
                     f"(integration.retries)" if again else "")
            lines.append(f"{self.path}: {len(self.exceeded)} of {plural(R, 'realization')} "
                         f"exceeded energy_tolerance {self.tolerance:g}{after}: "
                         f"{shown(self.exceeded)} (energy_tolerance_exceeded in the output); "
                         f"use a smaller integration.dt")
        if self.reached_wall and not self.walls_expected:
            lines.append(f"{self.path}: energy reached a wall in {len(self.reached_wall)} of "
                         f"{plural(R, 'realization')}: {shown(self.reached_wall)} (wall_time in "
                         f"the output); the chain is too short for t_max (a larger chain.N or "
                         f"a smaller integration.t_max; output.walls: expected where the "
                         f"energy is meant to reach them)")
        if self.blown_up:
            lines.append(f"{self.path}: {len(self.blown_up)} of {plural(R, 'realization')} blew "
                         f"up: {shown(b[0] for b in self.blown_up)} (blow_up_time in the "
                         f"output)")
        return lines

    def problems(self) -> list[str]:
        """One line per blown-up realization (the run's other realizations are kept)."""
        runaway = (f", or, if it blows up at that dt too, a contact ran past the {self.model} "
                   f"potential's barrier, which no dt mends (docs/STABILITY.md): use model "
                   f"hertz or a smaller amplitude" if self.model in with_runaway() else "")
        return [f"realization {i} blew up at t = {t:g} (energy error {e:.2e}); its later "
                f"samples are NaN; try integration.dt: {d:g}{runaway}"
                for i, t, e, d in self.blown_up]
