"""Contact forces, stiffnesses and energies: plain numba kernels over flat float64 arrays.

All quantities are in normalized units (docs/MODEL.md §2).  Array layout (see chain.py): beads
n = 0..N+1 with walls u[0] = u[N+1] = 0; contact c joins beads c-1 and c, c = 1..N+1, and its
compression relative to rest is x_c = u[c-1] - u[c].  Kernels act on the beads lo..hi
(1 <= lo <= hi <= N) and read u at lo-1 and hi+1, which are either walls or at rest.

Hertz with F > 0 uses the exact-rest form of docs/MODEL.md §3: with y = x/delta' and s = sqrt(1+y)
the contact force is (1/6)[1 + y]_+^(3/2), and only its change
    g(y) = [1+y]_+^(3/2) - 1 = y (2 + y + s) / (1 + s)    (g = -1 in a gap, y <= -1)
(computed division-free, see g_hertz)
enters the bead force f_n = (g(y_n) - g(y_{n+1})) / 6.  g(0) = 0 exactly, so a chain at rest
stays exactly at rest, and there is no cancellation for tiny y.

The FPUT laws (docs/MODEL.md §7) are the Hertz force expanded about the precompression, its
static part cancelled as above: c = K2 x + K3 x^2 (FPUT3) or K2 x + K3 x^2 + K4 x^3 (FPUT4), with
K2 = K', K3, K4 from chain.fput_coefficients; c(0) = 0 exactly, and a contact never opens.

A law is a row of each loop kernel, as a method is a row of integrators._TABLE: one
branch-free loop per model (the model test outside the loops) for the force
(``_contact_forces``), the force and stiffness (``_contact_forces_stiffness``: the corrector,
the tangent map, stability.py) and the contact energy (``contact_energy``); the kick, the
corrector, the tangent kick and the stage loop are shared by every law.

Arguments: the chain as one ``chain.ChainArrays`` (model code, invm, A, delta, invdelta, K, K3,
K4), the scratch arrays as one ``Scratch`` and a deviation vector as one ``Deviation``; the outer
kernels unpack them on entry, the loop kernels (``_contact_forces`` ...) take plain arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numba.core.dispatcher import Dispatcher

from ..physics.laws import fput3, fput4, harmonic, hertz

_SIXTH = 1.0 / 6.0
#: the model codes the loops branch on, each a law's (physics/laws/)
HERTZ, HERTZ_F0, HARMONIC, FPUT3, FPUT4 = (hertz.CODE, hertz.CODE_SONIC, harmonic.CODE,
                                           fput3.CODE, fput4.CODE)


class Scratch(NamedTuple):
    """Scratch arrays of length N+2 the kernels overwrite: contact forces c, stiffnesses k,
    and w (the corrector's M^-1 f, the tangent kick's force changes)."""

    c: np.ndarray
    k: np.ndarray
    w: np.ndarray


class Deviation(NamedTuple):
    """Deviation vectors (du, dp) of beads 0..N+1 (tangent dynamics, docs/CHAOS.md): k of
    them one after the other, du.size = dp.size = k (N+2); arrays of size 0: none."""

    du: np.ndarray
    dp: np.ndarray


def _compiled(module, form):
    """A law's three per-contact kernels (physics/laws/base.py), compiled to be inlined into
    the loops below: (force, force and stiffness, energy).  The plain helpers they call (the
    law module's ``HELPERS``) are compiled in their module's namespace first, where the
    kernels look them up."""
    inline = njit(inline="always")
    for name in getattr(module, "HELPERS", ()):
        helper = getattr(module, name)
        if not isinstance(helper, Dispatcher):
            setattr(module, name, inline(helper))
    return inline(form.force), inline(form.force_stiffness), inline(form.energy)


_hz_c, _hz_ck, _hz_v = _compiled(hertz, hertz.LAW.form)
_h0_c, _h0_ck, _h0_v = _compiled(hertz, hertz.LAW.sonic)
_ha_c, _ha_ck, _ha_v = _compiled(harmonic, harmonic.LAW.form)
_f3_c, _f3_ck, _f3_v = _compiled(fput3, fput3.LAW.form)
_f4_c, _f4_ck, _f4_v = _compiled(fput4, fput4.LAW.form)
g_and_root = hertz.g_and_root  # compiled by _compiled


@njit(inline="always")
def g_hertz(y):
    """g(y) = [1+y]_+^(3/2) - 1 of Hertz's law (physics/laws/hertz.py: g_and_root)."""
    return g_and_root(y)[0]


@njit(inline="always")
def contact_energy(model, x, A, delta, invdelta, K, K3, K4):
    """Potential V of one contact (Eq. 4), zero at rest: the law's of this model code
    (physics/laws/)."""
    if model == HERTZ:
        return _hz_v(x, A, delta, invdelta, K, K3, K4)
    elif model == HERTZ_F0:
        return _h0_v(x, A, delta, invdelta, K, K3, K4)
    elif model == FPUT3:
        return _f3_v(x, A, delta, invdelta, K, K3, K4)
    elif model == FPUT4:
        return _f4_v(x, A, delta, invdelta, K, K3, K4)
    return _ha_v(x, A, delta, invdelta, K, K3, K4)


_JIT = dict(cache=True, error_model="numpy")  # IEEE division: no zero checks, vectorizable


# The kernels below work on views  a[lo-1 : hi+2]  of every array, so that their loops start
# at constant indices: numba then knows no index is negative, drops the wrap-around checks and
# vectorizes (measured 4x; see docs/PERFORMANCE.md).  In a view of size m, local index i is
# bead lo-1+i; beads 1..m-2 move, contacts 1..m-1 (between i-1 and i) act.


@njit(**_JIT)
def _contact_forces(model, u, A, invdelta, K, K3, K4, c):
    """c[i] = force of contact i = 1..m-1 of the views (HERTZ: without the static 1/6).

    One branch-free loop per model (the model test is outside the loops).
    """
    m = u.size
    if model == HERTZ:
        for i in range(1, m):
            c[i] = _hz_c(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    elif model == HERTZ_F0:
        for i in range(1, m):
            c[i] = _h0_c(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    elif model == FPUT3:
        for i in range(1, m):
            c[i] = _f3_c(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    elif model == FPUT4:
        for i in range(1, m):
            c[i] = _f4_c(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    else:
        for i in range(1, m):
            c[i] = _ha_c(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])


@njit(**_JIT)
def _contact_forces_stiffness(model, u, A, invdelta, K, K3, K4, c, k):
    """_contact_forces and the stiffnesses k[i] = dc/dx (0 in a gap; FPUT: K2 + 2 K3 x
    (+ 3 K4 x^2))."""
    m = u.size
    if model == HERTZ:
        for i in range(1, m):
            c[i], k[i] = _hz_ck(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    elif model == HERTZ_F0:
        for i in range(1, m):
            c[i], k[i] = _h0_ck(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    elif model == FPUT3:
        for i in range(1, m):
            c[i], k[i] = _f3_ck(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    elif model == FPUT4:
        for i in range(1, m):
            c[i], k[i] = _f4_ck(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])
    else:
        for i in range(1, m):
            c[i], k[i] = _ha_ck(u[i - 1] - u[i], A[i], invdelta[i], K[i], K3[i], K4[i])


@njit(**_JIT)
def kick(chain, h, u, p, scratch, lo, hi, hd=0.0):
    """p_n += h f_n(u) for n = lo..hi (one sqrt per contact); then, if hd != 0, the drift
    u_n += hd p_n / m_n that follows it, fused into the same pass.  ``chain``: ChainArrays;
    ``scratch``: Scratch (only c is used)."""
    model, invm, A, invdelta, K = chain.model, chain.invm, chain.A, chain.invdelta, chain.K
    K3, K4 = chain.K3, chain.K4
    c = scratch.c
    a, b = lo - 1, hi + 2
    uu, pp, cc, mm = u[a:b], p[a:b], c[a:b], invm[a:b]
    _contact_forces(model, uu, A[a:b], invdelta[a:b], K[a:b], K3[a:b], K4[a:b], cc)
    if hd != 0.0:
        for i in range(1, uu.size - 1):
            pi = pp[i] + h * (cc[i] - cc[i + 1])
            pp[i] = pi
            uu[i] += hd * pi * mm[i]
    else:
        for i in range(1, uu.size - 1):
            pp[i] += h * (cc[i] - cc[i + 1])


@njit(**_JIT)
def kick_tangent(chain, h, u, p, dev, scratch, lo, hi, hd=0.0):
    """The kick and its tangent map at the same u (docs/CHAOS.md), one sqrt per contact:
    p_n += h f_n(u) as ``kick``, and for each deviation vector dp_n += h (dc_n - dc_{n+1})
    = -h (H(u) du)_n with dc_i = k_i (du_{i-1} - du_i) the change of contact force i (k_i = 0
    across an open gap, and for F = 0 wherever a contact does not touch); then, if hd != 0,
    the drift that follows, for (u, p) and for every (du, dp), fused into the same pass.
    ``chain``: ChainArrays; ``dev``: the Deviation, k vectors of beads 0..N+1 one after the
    other (du.size = k (N+2)), all moved by the one stiffness computation; ``scratch``:
    Scratch (c, k, w)."""
    model, invm, A, invdelta, K = chain.model, chain.invm, chain.A, chain.invdelta, chain.K
    K3, K4 = chain.K3, chain.K4
    du, dp = dev.du, dev.dp
    c, k, w = scratch.c, scratch.k, scratch.w
    a, b = lo - 1, hi + 2
    uu, pp, cc, mm = u[a:b], p[a:b], c[a:b], invm[a:b]
    kk, ww = k[a:b], w[a:b]
    _contact_forces_stiffness(model, uu, A[a:b], invdelta[a:b], K[a:b], K3[a:b], K4[a:b], cc,
                              kk)
    m = uu.size
    if hd != 0.0:
        for i in range(1, m - 1):
            q = pp[i] + h * (cc[i] - cc[i + 1])  # the orbit's kick, as in kick
            pp[i] = q
            uu[i] += hd * q * mm[i]
    else:
        for i in range(1, m - 1):
            pp[i] = pp[i] + h * (cc[i] - cc[i + 1])  # the orbit's kick, as in kick
    size = u.size
    for j in range(du.size // size):
        duu, dpp = du[j * size + a:j * size + b], dp[j * size + a:j * size + b]
        for i in range(1, m):
            ww[i] = kk[i] * (duu[i - 1] - duu[i])
        if hd != 0.0:
            for i in range(1, m - 1):
                qi = dpp[i] + h * (ww[i] - ww[i + 1])
                dpp[i] = qi
                duu[i] += hd * qi * mm[i]
        else:
            for i in range(1, m - 1):
                dpp[i] += h * (ww[i] - ww[i + 1])


@njit(**_JIT)
def _accelerations(c, invm, w):
    """w_i = (c_i - c_{i+1}) / m_i = f_i / m_i, i = 1..m-2."""
    for i in range(1, w.size - 1):
        w[i] = (c[i] - c[i + 1]) * invm[i]


@njit(**_JIT)
def drift(h, u, p, invm, lo, hi):
    """u_n += h p_n / m_n for n = lo..hi."""
    uu, pp, mm = u[lo:hi + 1], p[lo:hi + 1], invm[lo:hi + 1]
    for i in range(uu.size):
        uu[i] += h * pp[i] * mm[i]


@njit(**_JIT)
def corrector(chain, h3, u, p, scratch, lo, hi, hd=0.0):
    """SABA corrector kick p <- p - h3 * H(u) M^-1 f(u) (docs/MODEL.md §4), then the drift hd.

    H is the tridiagonal Hessian of V: (H w)_n = k_n (w_n - w_{n-1}) + k_{n+1} (w_n - w_{n+1})
    with w = M^-1 f and w = 0 at the walls (or at the rest sites just outside lo..hi).
    ``chain``: ChainArrays; ``scratch``: Scratch (c, k, w).
    """
    model, invm, A, invdelta, K = chain.model, chain.invm, chain.A, chain.invdelta, chain.K
    K3, K4 = chain.K3, chain.K4
    c, k, w = scratch.c, scratch.k, scratch.w
    a, b = lo - 1, hi + 2
    uu, pp, mm, cc, kk, ww = u[a:b], p[a:b], invm[a:b], c[a:b], k[a:b], w[a:b]
    _contact_forces_stiffness(model, uu, A[a:b], invdelta[a:b], K[a:b], K3[a:b], K4[a:b], cc,
                              kk)
    m = uu.size
    ww[0] = 0.0
    ww[m - 1] = 0.0
    _accelerations(cc, mm, ww)
    if hd != 0.0:
        for i in range(1, m - 1):
            pi = pp[i] - h3 * (kk[i] * (ww[i] - ww[i - 1]) + kk[i + 1] * (ww[i] - ww[i + 1]))
            pp[i] = pi
            uu[i] += hd * pi * mm[i]
    else:
        for i in range(1, m - 1):
            pp[i] -= h3 * (kk[i] * (ww[i] - ww[i - 1]) + kk[i + 1] * (ww[i] - ww[i + 1]))


@njit(**_JIT)
def bead_energies(chain, u, p, out, lo, hi):
    """E_n = p_n^2 / (2 m_n) + (V_n + V_{n+1}) / 2 for n = lo..hi (Eq. 3); others untouched.
    ``chain``: ChainArrays, or the plain tuple of its fields (measures.energies passes that)."""
    model, invm, A, delta, invdelta, K, K3, K4 = chain
    vl = contact_energy(model, u[lo - 1] - u[lo], A[lo], delta[lo], invdelta[lo], K[lo], K3[lo],
                        K4[lo])
    for n in range(lo, hi + 1):
        vr = contact_energy(model, u[n] - u[n + 1], A[n + 1], delta[n + 1], invdelta[n + 1],
                            K[n + 1], K3[n + 1], K4[n + 1])
        out[n] = 0.5 * p[n] * p[n] * invm[n] + 0.5 * (vl + vr)
        vl = vr
