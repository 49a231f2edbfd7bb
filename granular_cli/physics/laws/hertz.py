"""Hertz's law (docs/MODEL.md §1, §3): the force A'_n [delta'_n + x]_+^(3/2) of contact n,
x = u_{n-1} - u_n; with precompression (F > 0) in the exact-rest form, without (F = 0) the
sonic vacuum.

With F > 0 and y = x / delta', s = sqrt(1 + y), the force less its static part 1/6 is
(1/6) g(y) with g(y) = [1+y]_+^(3/2) - 1 (g = -1 in a gap, y <= -1), computed division-free
(g_and_root); g(0) = 0 exactly, so a chain at rest stays exactly at rest.  The stiffness is
(1/4) s / delta'; the energy V = (delta'/15)(s-1)^2 ((s+2)s+3)s + 1.5) in contact and
-delta'/15 - x/6 in a gap (cancellation-free about rest).  With F = 0: c = A' [x]_+^(3/2),
k = (3/2) A' [x]_+^(1/2), V = (2/5) A' [x]_+^(5/2).
"""

from __future__ import annotations

import math

from .base import AdviceRow, Form, Law

#: model codes compiled into the kernels (forces.py)
CODE = 0  # F > 0: the exact-rest form
CODE_SONIC = 1  # F = 0: the sonic vacuum, delta = 0

_SIXTH = 1.0 / 6.0
#: plain functions the kernels below call: compiled in place with them (forces._compiled)
HELPERS = ("g_and_root",)


def g_and_root(y):
    """(g(y), s) with g(y) = [1+y]_+^(3/2) - 1 and s = sqrt([1+y]_+): the force change and
    the stiffness factor, one sqrt; accurate to ~4e-16 relative for every y, g(0) = 0 exactly.

    d = s - 1 with s = sqrt(1+y) has an absolute rounding error ~1e-16, fatal for tiny y; one
    Newton step on d^2 + 2d - y = 0 with the approximate reciprocal 1/(2+2d) ~ (1-d)/2 (only
    needed, and only accurate, for |d| < 1/2) restores full relative accuracy.  Then
    g = (1+d)^3 - 1 = d (d^2 + 3d + 3).  Division-free: ~1.4x faster than
    y (2 + y + s) / (1 + s) and as accurate (see docs/PERFORMANCE.md).  y <= -1 (a gap) gives
    d = -1 and g = -1 exactly.
    """
    y = max(y, -1.0)
    s = math.sqrt(1.0 + y)
    d = s - 1.0
    r = d * (d + 2.0) - y
    d -= r * ((0.5 - 0.5 * d) if abs(d) < 0.5 else 0.0)
    return d * ((d + 3.0) * d + 3.0), s


def force(x, A, invdelta, K, K3, K4):
    return _SIXTH * g_and_root(x * invdelta)[0]


def force_stiffness(x, A, invdelta, K, K3, K4):
    g, s = g_and_root(x * invdelta)
    return _SIXTH * g, 0.25 * s * invdelta


def energy(x, A, delta, invdelta, K, K3, K4):
    y = x * invdelta
    if y > -1.0:
        s = math.sqrt(1.0 + y)
        sm1 = y / (1.0 + s)
        return delta / 15.0 * sm1 * sm1 * (((s + 2.0) * s + 3.0) * s + 1.5)
    return -delta / 15.0 - x * _SIXTH


def sonic_force(x, A, invdelta, K, K3, K4):
    x = max(x, 0.0)
    return A * x * math.sqrt(x)


def sonic_force_stiffness(x, A, invdelta, K, K3, K4):
    x = max(x, 0.0)
    s = math.sqrt(x)
    return A * x * s, 1.5 * A * s


def sonic_energy(x, A, delta, invdelta, K, K3, K4):
    if x > 0.0:
        return 0.4 * A * x * x * math.sqrt(x)
    return 0.0


LAW = Law(
    name="hertz", label="Hertz",
    summary="Hertz's law A [delta + u_{n-1} - u_n]_+^(3/2), with or without precompression",
    form=Form(CODE, force, force_stiffness, energy),
    sonic=Form(CODE_SONIC, sonic_force, sonic_force_stiffness, sonic_energy, overlap=False,
               linear_spectrum=False),
    contacts_open=True,
    advice=AdviceRow(rank=3, speedup=1.0),
)
