"""A method bound to one chain: the Python face of the stage loop (integrators.integrate).

``Stepper`` holds the chain's arrays, the scratch arrays, the active window and the gap watch,
and advances a state by a number of steps; ``Tangent`` is a deviation vector it can carry
along (tangent dynamics, docs/CHAOS.md).  No I/O, no observables.
"""

from __future__ import annotations

import math
from typing import Optional, Union

import numpy as np

from ..physics.chain import Chain
from ..ensemble.engines import DEFAULT, Engine
from .forces import Deviation, Scratch
from .methods import CORRECTOR, TANGENT_METHODS, Method, get_method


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
        self.tangent: Optional[Tangent] = None
        self._none = tuple(Deviation(np.zeros(0), np.zeros(0)))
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

    def damp(self, g: float, opens: bool) -> None:
        """Dashpots g (v_{n-1} - v_n) across every closed contact from now on
        (integrators.dashpots; ``opens``: contacts open where delta_n + u_{n-1} - u_n <= 0);
        ``work[1]`` holds the energy they take.  Their solve couples the whole chain: the
        stepper must integrate beads 1..N (window=False)."""
        if self.windowed:
            raise ValueError("dashpots couple every bead: Stepper(window=False)")
        self._damping = np.array([g, 1.0 if opens else 0.0], dtype=np.float64)
        self._scene = (self._drive, self._damping, self.work)

    def watch(self, contacts: np.ndarray, first_open: Optional[np.ndarray] = None) -> None:
        """Check the consecutive ``contacts`` for an opening before every kick from now on:
        ``first_open`` (int64, one per contact, -1 = never open) gets the steps done before
        the step of the first opening (integrators.watch_gaps), counted from advance's
        ``step0``."""
        self.watch_lo = int(contacts[0]) if contacts.size else 1
        self.first_open = (np.full(contacts.size, -1, np.int64) if first_open is None
                           else first_open)

    def follow(self, tangent: "Tangent") -> None:
        """Advance the deviation vector ``tangent`` with the orbit from now on, by the tangent
        map of every stage (integrators._stage); the window grows to cover its support.
        Methods with a corrector have none."""
        if any(k == CORRECTOR for k in self.method.kinds):
            raise ValueError(f"method {self.method.name} has no tangent map here (its "
                             f"corrector's is singular where a contact closes); tangent "
                             f"dynamics needs one of {', '.join(TANGENT_METHODS)}")
        self.tangent = tangent
        moving = np.flatnonzero((tangent.du[1:-1] != 0.0) | (tangent.dp[1:-1] != 0.0)) + 1
        if self.windowed and moving.size:  # the window looks for support only inside itself
            self.window[0] = min(self.window[0], moving[0])
            self.window[1] = max(self.window[1], moving[-1])

    def advance(self, u: np.ndarray, p: np.ndarray, n_steps: int, step0: int = 0) -> None:
        """n_steps steps; step0 = the steps done before (it numbers the gap watch's and, with a
        drive, sets the stages' times: a caller that leaves it 0 restarts the wall at t = 0).
        A followed deviation vector is renormalized afterwards if its norm left the safe
        range (Tangent.keep_safe)."""
        w = self.tangent
        self._advance(self._stages, int(n_steps), float(self.dt), self._chain, u, p,  # a Job
                      self._scratch, (self.window, self._check, self._reach),  # Window
                      (self.watch_lo, self.first_open, int(step0)),  # Watch
                      self._none if w is None else (w.du, w.dp),  # Deviation
                      self._scene)  # Scene
        if w is not None:
            w.keep_safe()


class Tangent:
    """A deviation vector w = (du, dp) of the orbit (p = m du/dt, normalized units) and the
    logarithm of the norms divided out of it so far: ln ||w(t)|| / ||w(0)|| = log_norm +
    ln ||w||, with ||w||^2 = sum_n (du_n^2 + dp_n^2) over beads 1..N (walls are 0).

    w is linear in w(0), so dividing it by its norm changes nothing but the bookkeeping: it is
    renormalized whenever its norm leaves SAFE (checked after every advance, i.e. at least
    every BLOWUP_CHECK_STEPS steps) and at every sample (``renormalize``)."""

    SAFE = (1e-100, 1e100)

    def __init__(self, du: np.ndarray, dp: np.ndarray, log_norm: float = 0.0):
        self.du, self.dp, self.log_norm = du, dp, float(log_norm)

    def norm(self) -> float:
        # numpy's pairwise sums, not np.dot: BLAS picks its kernel (and its order of
        # summation) by the CPU; the pairwise order is fixed (docs/USER_GUIDE.md, "Long runs")
        return math.sqrt(float(np.sum(self.du * self.du)) + float(np.sum(self.dp * self.dp)))

    def renormalize(self) -> float:
        """Divide w by its norm and add ln ||w|| to log_norm; return ln ||w(t)|| / ||w(0)||."""
        n = self.norm()
        if n > 0 and np.isfinite(n):
            self.du /= n
            self.dp /= n
            self.log_norm += math.log(n)  # the C library's, not numpy's CPU-dispatched log
        else:
            self.log_norm = np.nan
        return self.log_norm

    def keep_safe(self) -> None:
        n = self.norm()
        if not self.SAFE[0] < n < self.SAFE[1]:
            self.renormalize()
