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

import math

import numpy as np
from numba import njit

from ..physics import boundaries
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


class Scene(NamedTuple):
    """What acts on the chain besides its contacts and fixed walls (docs/MODEL.md §9), each an
    array of size 0 where nothing does: ``drive`` = [a, w, T], the left wall moved as
    u_0(t) = a r(t) sin(w t), r the ramp from 0 to 1 over [0, T] (wall_motion,
    boundaries.DrivenWall); ``damping`` =
    [g, opens, root]: a dashpot g (v_{n-1} - v_n) across every closed contact (opens: 1 where a
    contact opens when delta_n + u_{n-1} - u_n <= 0, Hertz's; 0: always closed), times the
    square root of its overlap where root = 1 (Kuwabara-Kono); ``work`` =
    [W_in, W_diss], the wall's work on the chain and the energy the dashpots took since
    t = 0, added to in place."""

    drive: np.ndarray
    damping: np.ndarray
    work: np.ndarray


#: (u_0, du_0/dt) of the driven wall at time t (physics/boundaries.py: the formula)
wall_motion = njit(cache=True)(boundaries.wall_motion)


@njit(cache=True)
def _stage(kind, h, hd, chain, u, p, scratch, dev, lo, hi):
    """Apply one stage of step h (a tau for a drift or kick, a tau^3 for a corrector, a its
    coefficient); a kick or corrector also applies the drift of step hd that follows it, fused
    into its last pass (hd = 0: none).  With deviation vectors ``dev`` (arrays of size > 0:
    k vectors of N+2 one after the other) the stage's tangent map is applied to each too: a drift moves du by h M^-1 dp, a kick moves
    dp by -h H(u) du at the u of that kick (forces.kick_tangent).  The corrector has no tangent
    here (Stepper refuses SABA2C with one)."""
    tangent = dev.du.size > 0
    if kind == DRIFT:
        drift(h, u, p, chain.invm, lo, hi)
        size = u.size
        for j in range(dev.du.size // size):  # each deviation vector (beads 0..N+1 each)
            drift(h, dev.du[j * size:(j + 1) * size], dev.dp[j * size:(j + 1) * size],
                  chain.invm, lo, hi)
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
    """Is bead n away from rest: u, p (or one of the deviation vectors dev, if any) non-zero?"""
    if u[n] != 0.0 or p[n] != 0.0:
        return True
    for i in range(n, dev.du.size, u.size):  # bead n of each deviation vector
        if dev.du[i] != 0.0 or dev.dp[i] != 0.0:
            return True
    return False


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
def _stage_times(kinds, coefs):
    """The time of stage j of a step, in units of the step: the drift coefficients before it."""
    out = np.zeros(kinds.size)
    for j in range(1, kinds.size):
        out[j] = out[j - 1] + (coefs[j - 1] if kinds[j - 1] == DRIFT else 0.0)
    return out


@njit(inline="always")
def _closed(opens, delta, u, c):
    """Is contact c (beads c-1, c) closed: always for a law whose contacts never open
    (opens = 0), else where delta_c + u_{c-1} - u_c > 0."""
    return opens == 0.0 or delta[c] + u[c - 1] - u[c] > 0.0


@njit(inline="always")
def _weight(opens, root, delta, u, c):
    """The dashpot of contact c in units of g: 0 where it is open; where it is closed 1
    (root = 0: linear dashpots), or the square root of its overlap delta_c + u_{c-1} - u_c
    (root = 1: Kuwabara-Kono's viscoelastic Hertz contact)."""
    if not _closed(opens, delta, u, c):
        return 0.0
    if root == 0.0:
        return 1.0
    return math.sqrt(max(delta[c] + u[c - 1] - u[c], 0.0))


@njit(cache=True)
def dashpots(h, g, opens, root, chain, u, p, scratch, drive, t, work):
    """The dashpots' flow over h: M dv/dt = -g L v (+ the driven wall's velocity at contact 1),
    L the Laplacian of the closed contacts (the two wall contacts included) weighted by
    _weight (1, or with ``root`` = 1 the square root of each overlap: Kuwabara-Kono), positions
    fixed, so the weights too; by Crank-Nicolson (implicit midpoint, second order, stable for
    any h), a tridiagonal solve over beads 1..N.  Its discrete energy identity is exact: the
    kinetic energy changes by h (v~_0 - v~_1) g w_1 v~_0 - h g sum_c w_c (v~_{c-1} - v~_c)^2,
    v~ the midpoint velocities, so the second sum goes to work[1] (W_diss) and the first to
    work[0] (W_in, the driven wall's; v~_0 = du_0/dt(t), 0 at a fixed wall).  scratch.c, .k,
    .w hold the old velocities and the solve."""
    N = u.size - 2
    invm, delta = chain.invm, chain.delta
    v0, cp, dp = scratch.c, scratch.k, scratch.w
    wall = wall_motion(drive, t)[1] if drive.size > 0 else 0.0
    for n in range(N + 2):
        v0[n] = p[n] * invm[n]
    v0[0], v0[N + 1] = wall, 0.0
    # kappa_c = g where contact c is closed (Thomas: cp the super-diagonal over the diagonal)
    prev_k = g * _weight(opens, root, delta, u, 1)
    for n in range(1, N + 1):
        k_right = g * _weight(opens, root, delta, u, n + 1)
        m = 1.0 / invm[n]
        diag = m + 0.5 * h * (prev_k + k_right)
        rhs = (m * v0[n] - 0.5 * h * ((prev_k + k_right) * v0[n] - prev_k * v0[n - 1]
                                      - k_right * v0[n + 1]))
        if n == 1:
            rhs += 0.5 * h * prev_k * wall  # the wall's velocity at the new time, the same
            denom = diag
            dp[n] = rhs / denom
        else:
            denom = diag + 0.5 * h * prev_k * cp[n - 1]
            dp[n] = (rhs + 0.5 * h * prev_k * dp[n - 1]) / denom
        cp[n] = -0.5 * h * k_right / denom
        prev_k = k_right
    vn = dp[N]
    p[N] = vn / invm[N]
    for n in range(N - 1, 0, -1):
        vn = dp[n] - cp[n] * vn
        p[n] = vn / invm[n]
    lost = 0.0  # the energy identity, at the midpoint velocities
    vm_left = wall
    for c in range(1, N + 2):
        vm_right = 0.5 * (v0[c] + p[c] * invm[c]) if c <= N else 0.0
        w = _weight(opens, root, delta, u, c)
        if w > 0.0:
            dv = vm_left - vm_right
            lost += w * dv * dv
            if c == 1:
                work[0] += h * g * w * dv * wall
        vm_left = vm_right
    work[1] += h * g * lost


@njit(cache=True)
def integrate(stages, n_steps, tau, chain, u, p, scratch, window, watch, dev, scene):
    """``_run`` over n_steps steps; with dashpots (scene.damping), Strang's splitting around
    each step: the dashpots over tau/2 (dashpots), the method's step, the dashpots over tau/2
    (second order overall, whatever the method's).  See _run for the rest."""
    drive, damping, work = scene
    if damping.size == 0:
        _run(stages, n_steps, tau, chain, u, p, scratch, window, watch, dev, drive, work)
        return
    watch_lo, first_open, step0 = watch
    g, opens, root = damping[0], damping[1], damping[2]
    for k in range(n_steps):
        t = (step0 + k) * tau
        dashpots(0.5 * tau, g, opens, root, chain, u, p, scratch, drive, t, work)
        _run(stages, 1, tau, chain, u, p, scratch, window, Watch(watch_lo, first_open, step0 + k),
             dev, drive, work)
        dashpots(0.5 * tau, g, opens, root, chain, u, p, scratch, drive, t + tau, work)


@njit(cache=True)
def _run(stages, n_steps, tau, chain, u, p, scratch, window, watch, dev, drive, work):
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

    A driven wall (``scene``, a Scene, with a drive): the stages run at their times in the
    extended phase space of H(u, p, t) (time advances with the drifts), and before each kick
    the wall is put where it is then, u_0 = u_0(t); the kick's change of the energy the wall
    puts in, h c_1 du_0/dt (c_1 the force of contact 1 at that kick, h its step), is added
    to scene.work, so that H - H(0) - W_in is the splitting's error alone, of the method's
    order.  The state returned has u_0 at the call's end time.  Step k of the call is step
    watch.step0 + k of the run: it sets the times.
    """
    kinds, coefs = stages
    win, check_every, reach = window
    watch_lo, first_open, step0 = watch
    driven = drive.size > 0
    times = _stage_times(kinds, coefs) if driven else coefs  # (unused without a drive)
    t = step0 * tau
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
        if driven and kind != DRIFT:  # the wall where it is at this stage's time
            j = (i - 1) % per + 1 if i > 0 else 0
            t = (step0 + (i - 1) // per + times[j]) * tau if i > 0 else step0 * tau
            u[0] = wall_motion(drive, t)[0]
        _stage(kind, h, ad * tau, chain, u, p, scratch, dev, lo, hi)
        if driven and kind == KICK:
            work[0] += h * scratch.c[1] * wall_motion(drive, t)[1]
        i += 2 if ad != 0.0 else 1
    if driven:
        u[0] = wall_motion(drive, (step0 + n_steps) * tau)[0]
    win[0] = lo
    win[1] = hi


@njit(cache=True)
def integrate_plain(stages, n_steps, tau, chain, u, p, scratch, window, watch, dev, scene):
    """``integrate`` for calls from Python (Stepper.advance): the same arguments, with each
    named tuple passed as a plain tuple of its fields in their order (``tuple(chain.kernel)``
    ...), rebuilt here at no cost.  numba types a named tuple argument at every call ~10x
    slower than a plain tuple (~2 us each, six per call: docs/PERFORMANCE.md)."""
    integrate(Stages(*stages), n_steps, tau, ChainArrays(*chain), u, p, Scratch(*scratch),
              Window(*window), Watch(*watch), Deviation(*dev), Scene(*scene))
