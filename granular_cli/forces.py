"""Contact forces, stiffnesses and energies: plain numba kernels over flat float64 arrays.

All quantities are in normalized units (SPEC §2).  Array layout (see chain.py): beads
n = 0..N+1 with walls u[0] = u[N+1] = 0; contact c joins beads c-1 and c, c = 1..N+1, and its
compression relative to rest is x_c = u[c-1] - u[c].  Kernels act on the beads lo..hi
(1 <= lo <= hi <= N) and read u at lo-1 and hi+1, which are either walls or at rest.

Hertz with F > 0 uses the exact-rest form of SPEC §3: with y = x/delta' and s = sqrt(1+y)
the contact force is (1/6)[1 + y]_+^(3/2), and only its change
    g(y) = [1+y]_+^(3/2) - 1 = y (2 + y + s) / (1 + s)    (g = -1 in a gap, y <= -1)
enters the bead force f_n = (g(y_n) - g(y_{n+1})) / 6.  g(0) = 0 exactly, so a chain at rest
stays exactly at rest, and there is no cancellation for tiny y.
"""

from __future__ import annotations

import math

from numba import njit

from .chain import HARMONIC, HERTZ, HERTZ_F0

_SIXTH = 1.0 / 6.0


@njit(inline="always")
def _g_hertz(y):
    """[1+y]_+^(3/2) - 1 without cancellation (SPEC §3)."""
    if y > -1.0:
        s = math.sqrt(1.0 + y)
        return y * (2.0 + y + s) / (1.0 + s)
    return -1.0


@njit(inline="always")
def _pow32(x):
    """[x]_+^(3/2)."""
    if x > 0.0:
        return x * math.sqrt(x)
    return 0.0


@njit(inline="always")
def contact_force(model, x, A, invdelta, K):
    """Force of one contact, without the static 1/6 for HERTZ (it cancels on every bead)."""
    if model == HERTZ:
        return _SIXTH * _g_hertz(x * invdelta)
    elif model == HERTZ_F0:
        return A * _pow32(x)
    return K * x


@njit(inline="always")
def contact_stiffness(model, x, A, invdelta, K):
    """k = dF/dx of one contact: (3/2) A [delta + x]_+^(1/2), or K for the harmonic chain."""
    if model == HERTZ:
        y = 1.0 + x * invdelta
        return 0.25 * math.sqrt(y) * invdelta if y > 0.0 else 0.0
    elif model == HERTZ_F0:
        return 1.5 * A * math.sqrt(x) if x > 0.0 else 0.0
    return K


@njit(inline="always")
def contact_energy(model, x, A, delta, invdelta, K):
    """Potential V of one contact (Eq. 4), zero at rest, cancellation-free (SPEC §3)."""
    if model == HERTZ:
        y = x * invdelta
        if y > -1.0:
            s = math.sqrt(1.0 + y)
            sm1 = y / (1.0 + s)
            return delta / 15.0 * sm1 * sm1 * (((s + 2.0) * s + 3.0) * s + 1.5)
        return -delta / 15.0 - x * _SIXTH
    elif model == HERTZ_F0:
        if x > 0.0:
            return 0.4 * A * x * x * math.sqrt(x)
        return 0.0
    return 0.5 * K * x * x


@njit(cache=True)
def kick(model, h, u, p, A, invdelta, K, lo, hi):
    """p_n += h f_n(u) for n = lo..hi: one force evaluation, one square root per contact."""
    cl = contact_force(model, u[lo - 1] - u[lo], A[lo], invdelta[lo], K[lo])
    for n in range(lo, hi + 1):
        cr = contact_force(model, u[n] - u[n + 1], A[n + 1], invdelta[n + 1], K[n + 1])
        p[n] += h * (cl - cr)
        cl = cr


@njit(cache=True)
def drift(h, u, p, invm, lo, hi):
    """u_n += h p_n / m_n for n = lo..hi."""
    for n in range(lo, hi + 1):
        u[n] += h * p[n] * invm[n]


@njit(cache=True)
def corrector(model, h3, u, p, invm, A, invdelta, K, w, k, lo, hi):
    """SABA corrector kick p <- p - h3 * H(u) M^-1 f(u) (SPEC §4), H the tridiagonal Hessian.

    (H w)_n = k_n (w_n - w_{n-1}) + k_{n+1} (w_n - w_{n+1}) with w = M^-1 f and w = 0 at the
    walls (or at the rest sites just outside lo..hi).  ``w`` and ``k`` are scratch arrays.
    """
    xl = u[lo - 1] - u[lo]
    cl = contact_force(model, xl, A[lo], invdelta[lo], K[lo])
    k[lo] = contact_stiffness(model, xl, A[lo], invdelta[lo], K[lo])
    for n in range(lo, hi + 1):
        xr = u[n] - u[n + 1]
        cr = contact_force(model, xr, A[n + 1], invdelta[n + 1], K[n + 1])
        k[n + 1] = contact_stiffness(model, xr, A[n + 1], invdelta[n + 1], K[n + 1])
        w[n] = (cl - cr) * invm[n]
        cl = cr
    w[lo - 1] = 0.0
    w[hi + 1] = 0.0
    for n in range(lo, hi + 1):
        p[n] -= h3 * (k[n] * (w[n] - w[n - 1]) + k[n + 1] * (w[n] - w[n + 1]))


@njit(cache=True)
def forces(model, u, A, invdelta, K, out):
    """f_n for all beads n = 1..N into out (for tests and diagnostics)."""
    N = u.size - 2
    out[0] = 0.0
    out[N + 1] = 0.0
    for n in range(1, N + 1):
        out[n] = (contact_force(model, u[n - 1] - u[n], A[n], invdelta[n], K[n])
                  - contact_force(model, u[n] - u[n + 1], A[n + 1], invdelta[n + 1], K[n + 1]))


@njit(cache=True)
def bead_energies(model, u, p, invm, A, delta, invdelta, K, out, lo, hi):
    """E_n = p_n^2 / (2 m_n) + (V_n + V_{n+1}) / 2 for n = lo..hi (Eq. 3); others untouched."""
    vl = contact_energy(model, u[lo - 1] - u[lo], A[lo], delta[lo], invdelta[lo], K[lo])
    for n in range(lo, hi + 1):
        vr = contact_energy(model, u[n] - u[n + 1], A[n + 1], delta[n + 1], invdelta[n + 1],
                            K[n + 1])
        out[n] = 0.5 * p[n] * p[n] * invm[n] + 0.5 * (vl + vr)
        vl = vr
