"""Symplectic splitting integrators as tables of coefficients over shared kernels
(docs/MODEL.md §4).

A method is one row: a palindromic sequence of stages, each a (kind, coefficient) pair:
    DRIFT      u += c tau p / m
    KICK       p += c tau f(u)
    CORRECTOR  p -= c tau^3 H(u) M^-1 f(u)       (SABA2C's corrector, c = g = (2 - sqrt 3)/24)
One stage loop (``integrate``) drives every method.  Between observations the last stage of a
step and the first stage of the next are of the same kind and merge into one (the end drifts
of ABA2, the end correctors of SABA2C: 2 g tau^3); the state is synchronized (the last stage
applied unmerged) only at the end of a call, i.e. before each observation.  A drift that
follows a kick or a corrector is fused into that stage's last pass over the beads.

Tangent dynamics (docs/CHAOS.md): the same loop carries a deviation vector (du, dp) through the
exact tangent map of every stage — a drift du += c tau M^-1 dp, a kick dp -= c tau H(u) du at
the u of that kick — for the methods without a corrector (names.TANGENT_METHODS).

The kernels take their arrays as named tuples: the method's table (``Stages``), the chain
(chain.ChainArrays), the scratch arrays and the deviation vector (forces.Scratch,
forces.Deviation), the active window (``Window``) and the gap watch (``Watch``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from ..physics.chain import ChainArrays
from .forces import Deviation, Scratch, corrector, drift, kick, kick_tangent
from ..interface.names import METHOD_NAMES, TANGENT_METHODS

#: stage kinds (compile-time constants in the kernels)
DRIFT, KICK, CORRECTOR = 0, 1, 2


class Stages(NamedTuple):
    """A method's stage table as the kernels take it: kinds (int64) and coefficients."""

    kinds: np.ndarray
    coefs: np.ndarray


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


@dataclass(frozen=True)
class Method:
    name: str
    order: int  # order of the energy error while the force is smooth
    kinds: tuple
    coefs: tuple
    reference: str

    @property
    def stages(self) -> Stages:
        """The stage table as the kernels take it (integrate)."""
        return Stages(np.array(self.kinds, dtype=np.int64), np.array(self.coefs, dtype=np.float64))

    def __post_init__(self):
        if self.kinds != tuple(reversed(self.kinds)) or len(self.kinds) < 3:
            raise ValueError(f"method {self.name}: the stage table must be palindromic")
        for kind, what in ((DRIFT, "drift"), (KICK, "kick")):  # consistent: one step is dt
            total = sum(c for k, c in zip(self.kinds, self.coefs) if k == kind)
            if abs(total - 1.0) > 1e-12:
                raise ValueError(f"method {self.name}: its {what} coefficients sum to "
                                 f"{total:.15g}, not 1")

    def force_evaluations_per_step(self) -> int:
        """Force evaluations per step with merged end stages (a corrector counts as one)."""
        n = sum(1 for k in self.kinds if k in (KICK, CORRECTOR))
        if self.kinds[0] == self.kinds[-1] and self.kinds[0] != DRIFT:
            n -= 1
        return n

    def reach_per_step(self) -> int:
        """Sites a disturbance can advance per step: 1 per kick, 2 per corrector (unmerged)."""
        return sum(1 if k == KICK else 2 if k == CORRECTOR else 0 for k in self.kinds)


_C1 = 0.5 - math.sqrt(3.0) / 6.0
_C2 = math.sqrt(3.0) / 3.0
_G = (2.0 - math.sqrt(3.0)) / 24.0

# ABA864 (Blanes, Casas, Farres, Laskar, Makazaga, Murua 2013): a1 b1 a2 b2 a3 b3 a4 b4 a4 b3 ...
_A864 = (0.0711334264982231177779, 0.241153427956640098736, 0.521411761772814789212,
         -0.333698616227678005727)
_B864 = (0.183083687472197221962, 0.310782859898574869508, -0.0265646185119588006972,
         0.0653961422823734184560)
# Yoshida / Forest-Ruth 4th order: drifts w1/2, (w0+w1)/2, (w0+w1)/2, w1/2; kicks w1, w0, w1
_W1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
_W0 = -(2.0 ** (1.0 / 3.0)) / (2.0 - 2.0 ** (1.0 / 3.0))


def _palindrome(drifts, kicks):
    """Stage table D d1 K k1 D d2 ... K kn D dn+1, mirrored: d's and k's of the first half."""
    kinds, coefs = [], []
    full_d = list(drifts) + list(reversed(drifts))
    full_k = list(kicks) + list(reversed(kicks[:-1]))
    for i, kc in enumerate(full_k):
        kinds += [DRIFT, KICK]
        coefs += [full_d[i], kc]
    kinds.append(DRIFT)
    coefs.append(full_d[-1])
    return tuple(kinds), tuple(coefs)


_TABLE = {
    "ABA2": Method("ABA2", 2, (DRIFT, KICK, DRIFT), (0.5, 1.0, 0.5), "leapfrog / Stormer-Verlet"),
    "SABA2": Method("SABA2", 2, (DRIFT, KICK, DRIFT, KICK, DRIFT),
                    (_C1, 0.5, _C2, 0.5, _C1), "Laskar & Robutel 2001"),
    "SABA2C": Method("SABA2C", 4, (CORRECTOR, DRIFT, KICK, DRIFT, KICK, DRIFT, CORRECTOR),
                     (_G, _C1, 0.5, _C2, 0.5, _C1, _G), "Laskar & Robutel 2001, with corrector"),
    "ABA864": Method("ABA864", 4, *_palindrome(_A864, _B864),
                     "Blanes, Casas, Farres, Laskar, Makazaga & Murua 2013"),
    "YOSHIDA4": Method("YOSHIDA4", 4, *_palindrome((_W1 / 2, (_W0 + _W1) / 2), (_W1, _W0)),
                       "Yoshida 1990 / Forest & Ruth 1990"),
}
METHODS = {name: _TABLE[name] for name in METHOD_NAMES}  # the names: names.py, defined once
#: names.TANGENT_METHODS (read by the spec without numba) follows from the stage kinds: the
#: methods without a corrector, whose every stage has its tangent map (_stage)
if TANGENT_METHODS != tuple(n for n, m in METHODS.items() if CORRECTOR not in m.kinds):
    raise ImportError(f"names.TANGENT_METHODS {TANGENT_METHODS} is not the methods without a "
                      f"corrector")


def get_method(name: str) -> Method:
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"unknown method '{name}' (allowed: {', '.join(METHODS)})") from None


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
