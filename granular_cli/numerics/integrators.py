"""Symplectic splitting integrators as tables of coefficients over shared kernels
(docs/MODEL.md §4).

A method is one row: a palindromic sequence of stages, each a (kind, coefficient) pair:
    DRIFT      u += c tau p / m
    KICK       p += c tau f(u)
    CORRECTOR  p -= c tau^3 H(u) M^-1 f(u)       (SABA2C's corrector, c = g = (2 - sqrt 3)/24)
The tables are data (methods.py); one stage loop (``integrate``) drives every method.  Between observations the last stage of a
step and the first stage of the next are of the same kind and merge into one (the end drifts
of ABA2, the end correctors of SABA2C: 2 g tau^3); the state is synchronized (the last stage
applied unmerged) only at the end of a call, i.e. before each observation.  A drift that
follows a kick or a corrector is fused into that stage's last pass over the beads.

Tangent dynamics (docs/CHAOS.md): the same loop carries a deviation vector (du, dp) through the
exact tangent map of every stage — a drift du += c tau M^-1 dp, a kick dp -= c tau H(u) du at
the u of that kick — for the methods without a corrector (methods.TANGENT_METHODS).

The kernels take their arrays as named tuples: the method's table (``Stages``), the chain
(chain.ChainArrays), the scratch arrays and the deviation vector (forces.Scratch,
forces.Deviation), the active window (``Window``) and the gap watch (``Watch``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..physics.chain import ChainArrays
from .forces import Deviation, Scratch, corrector, drift, kick, kick_tangent
from .methods import (CORRECTOR, DRIFT, KICK, METHODS, TANGENT_METHODS, Method,  # noqa: F401
                      Stages, get_method)

class Window(NamedTuple):
    """The active window: ``win`` = [lo, hi] (int64, updated in place), grown every
    ``check_every`` steps (0: never, the beads win[0]..win[1] always) by ``reach`` sites per
    step (Method.reach_per_step) plus margins."""

    win: np.ndarray
    check_every: int
    reach: int


class Watch(NamedTuple):
    """The gap watch: contacts lo .. lo + first_open.size - 1 (first_open int64, -1 = never
    open; size 0: no watch), numbered from step0 steps done before the call."""

    lo: int
    first_open: np.ndarray
    step0: int


@njit(cache=True)
def _stage(kind, h, hd, chain, u, p, scratch, dev, lo, hi):
    """Apply one stage of step h (a tau for a drift or kick, a tau^3 for a corrector, a its
    coefficient); a kick or corrector also applies the drift of step hd that follows it, fused
    into its last pass (hd = 0: none).  With a deviation vector ``dev`` (arrays of size > 0)
    the stage's tangent map is applied to it too: a drift moves du by h M^-1 dp, a kick moves
    dp by -h H(u) du at the u of that kick (forces.kick_tangent).  The corrector has no tangent
    here (Stepper refuses SABA2C with one)."""
    tangent = dev.du.size > 0
    if kind == DRIFT:
        drift(h, u, p, chain.invm, lo, hi)
        if tangent:
            drift(h, dev.du, dev.dp, chain.invm, lo, hi)
    elif kind == KICK:
        if tangent:
            kick_tangent(chain, h, u, p, dev, scratch, lo, hi, hd)
        else:
            kick(chain, h, u, p, scratch, lo, hi, hd)
    else:
        if tangent:  # not reachable through the spec or Stepper.follow, which refuse it first
            raise ValueError("the corrector has no tangent map")
        corrector(chain, h, u, p, scratch, lo, hi, hd)


@njit(cache=True)
def _stream(kinds, coefs, i, total):
    """Stage i of the stage stream of a run of steps: s0 | s1 .. s_{k-1}, s_k+s0 | ... | s_k.

    The end stage of each step and the start stage of the next are of the same kind
    (palindromic tables) and merge into one, except at the end of the stream.
    """
    per = kinds.size - 1
    if i == 0:
        return kinds[0], coefs[0]
    j = (i - 1) % per + 1
    if j == per and i != total - 1:
        return kinds[0], coefs[per] + coefs[0]
    return kinds[j], coefs[j]


@njit(cache=True)
def _moves(u, p, dev, n):
    """Is bead n away from rest: u, p (or the deviation vector dev, if any) non-zero?"""
    if u[n] != 0.0 or p[n] != 0.0:
        return True
    return dev.du.size > 0 and (dev.du[n] != 0.0 or dev.dp[n] != 0.0)


@njit(cache=True)
def _support_window(u, p, dev, lo, hi, N, margin):
    """Grow [lo, hi] to cover every non-zero u or p (and du, dp) in it, plus ``margin`` sites
    each side.  The deviation vector obeys the same light cone as the orbit."""
    a = lo
    while a <= hi and not _moves(u, p, dev, a):
        a += 1
    if a > hi:  # nothing moves: keep the window
        return lo, hi
    b = hi
    while not _moves(u, p, dev, b):
        b -= 1
    return max(1, min(lo, a - margin)), min(N, max(hi, b + margin))


@njit(cache=True)
def watch_gaps(u, delta, lo, first_open, step, a, b):
    """Contacts lo .. lo + first_open.size - 1 that are open now, delta_n + u_{n-1} - u_n < 0,
    and were never seen open before (first_open < 0) get first_open = step.  Only contacts
    a .. b are looked at: those of the active window (beads a-1 .. b at rest outside it have
    delta_n >= 0, closed)."""
    for j in range(max(0, a - lo), min(first_open.size, b - lo + 1)):
        if first_open[j] < 0:
            n = lo + j
            if delta[n] + u[n - 1] - u[n] < 0.0:
                first_open[j] = step


@njit(cache=True)
def integrate(stages, n_steps, tau, chain, u, p, scratch, window, watch, dev):
    """Advance (u, p) by n_steps steps of size tau with the method ``stages`` (Stages).

    ``chain``: chain.ChainArrays; ``scratch``: forces.Scratch, arrays of length N+2.  Acts on
    the beads window.win[0]..win[1] and returns with the state synchronized.  With
    window.check_every > 0 the window is an active region: every check_every steps it grows to
    cover the non-zero sites plus the distance a disturbance can travel before the next check
    (window.reach sites per step, see Method.reach_per_step).  Sites outside it are exactly at
    rest (exact-rest forces) and would stay exactly 0 if integrated, so the result is
    bit-identical to integrating the whole chain.  window.win is updated in place.

    Gap watch (``watch``, a Watch): before every kick, the contacts watch.lo ..
    watch.lo + first_open.size - 1 are checked at the u that kick uses (watch_gaps); a contact
    seen open for the first time gets first_open = the number of steps done before the step it
    happens in (watch.step0 for the first step of this call: its time is then the start of
    that step, within one tau of the kick).  first_open of size 0: no watch.  It only reads u:
    the numbers are the same.

    Tangent dynamics: with a deviation vector ``dev`` (forces.Deviation) of arrays of size N+2
    (size 0: none) it is advanced by the tangent map of every stage (see _stage), and the
    window covers its support too.  The orbit's numbers are the same with or without it.
    """
    kinds, coefs = stages
    win, check_every, reach = window
    watch_lo, first_open, step0 = watch
    delta = chain.delta
    if n_steps <= 0:
        return
    N = u.size - 2
    lo, hi = win[0], win[1]
    margin = reach * (check_every + 1) + 2
    per = kinds.size - 1
    total = n_steps * per + 1
    next_check = 0
    i = 0
    while i < total:
        if check_every > 0 and i >= next_check:
            lo, hi = _support_window(u, p, dev, lo, hi, N, margin)
            next_check += check_every * per
        kind, a = _stream(kinds, coefs, i, total)
        if kind == KICK and first_open.size > 0:  # a kick is stage i >= 1, of step (i - 1) // per
            watch_gaps(u, delta, watch_lo, first_open, step0 + (i - 1) // per, lo, hi + 1)
        ad = 0.0
        if kind != DRIFT and i + 1 < total:
            kind2, a2 = _stream(kinds, coefs, i + 1, total)
            if kind2 == DRIFT:  # fuse the following drift into this kick / corrector
                ad = a2
        h = a * tau * tau * tau if kind == CORRECTOR else a * tau
        _stage(kind, h, ad * tau, chain, u, p, scratch, dev, lo, hi)
        i += 2 if ad != 0.0 else 1
    win[0] = lo
    win[1] = hi


@njit(cache=True)
def integrate_plain(stages, n_steps, tau, chain, u, p, scratch, window, watch, dev):
    """``integrate`` for calls from Python (Stepper.advance): the same arguments, with each
    named tuple passed as a plain tuple of its fields in their order (``tuple(chain.kernel)``
    ...), rebuilt here at no cost.  numba types a named tuple argument at every call ~10x
    slower than a plain tuple (~2 us each, six per call: docs/PERFORMANCE.md)."""
    integrate(Stages(*stages), n_steps, tau, ChainArrays(*chain), u, p, Scratch(*scratch),
              Window(*window), Watch(*watch), Deviation(*dev))
