"""A method bound to one chain: the Python face of the stage loop (integrators.integrate).

``Stepper`` holds the chain's arrays, the scratch arrays, the active window and the gap watch,
and advances a state by a number of steps, carrying along the deviation vectors it follows
(tangents.py: a ``Tangent``, a ``TangentSet``; tangent dynamics, docs/CHAOS.md).  No I/O, no
observables.
"""

from __future__ import annotations

import math
from typing import Iterator, Optional, Union

import numpy as np

from ..physics.chain import Chain
from ..ensemble.engines import DEFAULT, Engine, Job
from .forces import Deviation, Scratch
from .methods import CORRECTOR, TANGENT_METHODS, Method, get_method
from .tangents import Tangent, TangentSet  # noqa: F401 (the deviation vectors it follows)


class Stepper:
    """A method bound to one chain: ``advance(u, p, n)`` integrates n steps and synchronizes.

    ``window=True`` integrates only the active region around the excitation (see
    integrators.integrate), bit-identical to the whole chain; ``window=False`` integrates
    beads 1..N always.  With the window, ``start`` (the excited bead, 1..N, or the beads
    (lo, hi) an extended initial state covers, e.g. a normal mode's, initial.support) is
    required: the window (the current [lo, hi]) starts as [start, start] (or [lo, hi]) and only
    grows, and it looks for motion only inside itself, so an excitation outside it would never
    be integrated.  ``engine`` advances the state (engines/: the numba CPU engine unless
    given); the stepper never calls a kernel itself.
    """

    CHECK_EVERY = 16  # steps between window updates

    def __init__(self, chain: Chain, method: Union[str, Method], dt: float, window: bool = False,
                 start: Union[int, tuple, None] = None, engine: Optional[Engine] = None):
        m = method if isinstance(method, Method) else get_method(method)
        self.chain, self.method, self.dt = chain, m, dt
        self.engine = engine or DEFAULT
        self._advance = self.engine.advance_one
        n = chain.N
        if window:
            if start is None:
                raise ValueError("Stepper(window=True) needs start, the excited bead (1..N): "
                                 "the window grows only from there")
            ends = tuple(start) if isinstance(start, (tuple, list)) and len(start) == 2 \
                else (start, start)
            for start in ends:
                if isinstance(start, bool) or not isinstance(start, (int, np.integer)) \
                        or not 1 <= start <= n:
                    raise ValueError(f"start must be a bead 1..N = 1..{n} (or a pair lo <= hi "
                                     f"of them), got {start!r}")
            if ends[0] > ends[1]:
                raise ValueError(f"start (lo, hi) needs lo <= hi, got {ends!r}")
            self.window = np.array(ends, dtype=np.int64)
        else:
            self.window = np.array([1, n], dtype=np.int64)
        self.windowed = window
        # the kernel tuples as plain tuples (integrators.integrate_plain: faster calls)
        self._stages = tuple(m.stages)
        self._chain = tuple(chain.kernel)
        self._scratch = tuple(Scratch(*(np.zeros(n + 2) for _ in range(3))))
        self._check = self.CHECK_EVERY if window else 0
        self._reach = m.reach_per_step()
        self.watch_lo = 1
        self.first_open = np.zeros(0, np.int64)
        self._none = tuple(Deviation(np.zeros(0), np.zeros(0)))
        self.tangents: tuple = ()  # what follow was given
        self._dev = self._none  # their arrays as the kernels take them (one flat pair)
        self._drive, self._damping = np.zeros(0), np.zeros(0)  # integrators.Scene: none
        self.work = np.zeros(2)  # [W_in, W_diss]: the driven wall's work, the dashpots' loss
        self._scene = (self._drive, self._damping, self.work)

    def drive(self, a: float, w: float, ramp: float) -> None:
        """Move the left wall as u_0(t) = a r(t) sin(w t) from now on (integrators.Scene,
        wall_motion); ``work`` holds the wall's work W_in.  The window starts at bead 1, where
        the wall pushes."""
        self._drive = np.array([a, w, ramp], dtype=np.float64)
        self._scene = (self._drive, self._damping, self.work)
        if self.windowed:  # the wall pushes bead 1: before the first window check (at rest,
            # nothing moves yet) the window must already hold what the push reaches
            margin = self._reach * (self._check + 1) + 2
            self.window[0] = 1
            self.window[1] = max(int(self.window[1]), min(self.chain.N, 1 + margin))

    def damp(self, g: float, opens: bool, root: bool = False) -> None:
        """Dashpots g (v_{n-1} - v_n) across every closed contact from now on
        (integrators.dashpots; ``opens``: contacts open where delta_n + u_{n-1} - u_n <= 0;
        ``root``: each times the square root of its overlap delta_n + u_{n-1} - u_n,
        Kuwabara-Kono's viscoelastic Hertz contact); ``work[1]`` holds the energy they take.
        Their solve couples the whole chain: the stepper must integrate beads 1..N
        (window=False)."""
        if self.windowed:
            raise ValueError("dashpots couple every bead: Stepper(window=False)")
        self._damping = np.array([g, 1.0 if opens else 0.0, 1.0 if root else 0.0],
                                 dtype=np.float64)
        self._scene = (self._drive, self._damping, self.work)

    def watch(self, contacts: np.ndarray, first_open: Optional[np.ndarray] = None) -> None:
        """Check the consecutive ``contacts`` for an opening before every kick from now on:
        ``first_open`` (int64, one per contact, -1 = never open) gets the steps done before
        the step of the first opening (integrators.watch_gaps), counted from advance's
        ``step0``."""
        self.watch_lo = int(contacts[0]) if contacts.size else 1
        self.first_open = (np.full(contacts.size, -1, np.int64) if first_open is None
                           else first_open)

    def follow(self, *tangents) -> None:
        """Advance the deviation vectors ``tangents`` (each a tangents.Tangent or TangentSet)
        with the orbit from now on, by the tangent map of every stage (integrators._stage); the
        window grows to cover their support.  Methods with a corrector have none.  With more
        than one, their arrays become rows of one pair of arrays the kernels move together
        (each object's du, dp then views of it, the values kept: arrays taken from the
        objects before this call are no longer theirs)."""
        if any(k == CORRECTOR for k in self.method.kinds):
            raise ValueError(f"method {self.method.name} has no tangent map here (its "
                             f"corrector's is singular where a contact closes); tangent "
                             f"dynamics needs one of {', '.join(TANGENT_METHODS)}")
        self.tangent = tangents[0] if len(tangents) == 1 else None
        if len(tangents) > 1:
            n = self.chain.N + 2
            rows = [w.du.reshape(-1, n).shape[0] for w in tangents]
            du, dp = np.zeros((sum(rows), n)), np.zeros((sum(rows), n))
            at = 0
            for w, k in zip(tangents, rows):
                shape = w.du.shape
                du[at:at + k], dp[at:at + k] = w.du.reshape(-1, n), w.dp.reshape(-1, n)
                w.du, w.dp = du[at:at + k].reshape(shape), dp[at:at + k].reshape(shape)
                at += k
            self.tangents, self._dev = tuple(tangents), (du.reshape(-1), dp.reshape(-1))
        for w in tangents:
            moving = np.flatnonzero(np.any((w.du.reshape(-1, self.chain.N + 2) != 0.0)
                                           | (w.dp.reshape(-1, self.chain.N + 2) != 0.0),
                                           axis=0)[1:-1]) + 1
            if self.windowed and moving.size:  # the window looks for support only inside itself
                self.window[0] = min(self.window[0], moving[0])
                self.window[1] = max(self.window[1], moving[-1])

    @property
    def tangent(self):
        """The deviation vector followed, where it is one (None: none, or several)."""
        return self.tangents[0] if len(self.tangents) == 1 else None

    @tangent.setter
    def tangent(self, w) -> None:
        self.tangents = () if w is None else (w,)
        self._dev = self._none if w is None else (w.du.reshape(-1), w.dp.reshape(-1))

    def advance(self, u: np.ndarray, p: np.ndarray, n_steps: int, step0: int = 0) -> None:
        """n_steps steps; step0 = the steps done before (it numbers the gap watch's and, with a
        drive, sets the stages' times: a caller that leaves it 0 restarts the wall at t = 0).
        Followed deviation vectors are kept in range afterwards (their ``keep_safe``: a
        Tangent renormalized if its norm left the safe range, a TangentSet orthonormalized);
        a TangentSet also at every multiple of its ``check_time`` (in steps from the start of
        the run, so that the calls are the same whoever makes them)."""
        for n, s in self._calls(int(n_steps), int(step0)):
            self._advance(*self._job(u, p, n, s))
            for w in self.tangents:
                w.keep_safe()

    def jobs(self, u: np.ndarray, p: np.ndarray, n_steps: int,
             step0: int = 0) -> Iterator[Job]:
        """``advance`` as the engine's jobs: each call of it as an engines.Job, for the caller
        to advance (with jobs of other realizations: an engine of batch > 1) before it takes the
        next; the deviation vectors are kept in range as ``advance`` keeps them."""
        for n, s in self._calls(int(n_steps), int(step0)):
            yield Job(*self._job(u, p, n, s))
            if self.tangents:
                with np.errstate(all="ignore"):
                    for w in self.tangents:
                        w.keep_safe()

    def _calls(self, n_steps: int, step0: int) -> list[tuple[int, int]]:
        """(steps, step0) of each call of the stage loop: one, or one to each multiple of a
        followed TangentSet's check_time."""
        times = [w.check_time for w in self.tangents if w.check_time is not None]
        if not times:
            return [(n_steps, step0)]
        every = max(1, int(min(times) / self.dt))
        calls, step, end = [], step0, step0 + n_steps
        while step < end:
            nxt = min(end, (step // every + 1) * every)
            calls.append((nxt - step, step))
            step = nxt
        return calls

    def _job(self, u, p, n_steps: int, step0: int) -> tuple:
        """The stage loop's arguments (engines.Job's fields) for n_steps steps from step0."""
        return (self._stages, n_steps, float(self.dt), self._chain, u, p, self._scratch,
                (self.window, self._check, self._reach),  # Window
                (self.watch_lo, self.first_open, step0),  # Watch
                self._dev,  # Deviation
                self._scene)  # Scene
