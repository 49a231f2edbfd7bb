"""Velocity fronts (docs/ANALYSIS.md, "Space-time maps and velocity fronts"): the leading
pulse of each velocity snapshot, its position n_f, amplitude and width, whether it is a pulse
carrying the motion, and the decay exponent gamma of its amplitude."""

from __future__ import annotations

import numpy as np

from .context import Reduction
from .numerics import fit_power_law, var_attrs

#: the front: the outermost bead with |v| >= FRONT_THRESHOLD max |v| -- the leading edge.
#: Ahead of it the motion falls off faster than exponentially (the discrete light cone), so
#: the edge moves by a few sites between 1e-4 and 1e-9 (docs/ANALYSIS.md)
FRONT_THRESHOLD = 1e-6
FRONT_WIDTH = 0.1  # the leading pulse: within this fraction of n_f (>= 10 beads) of the edge
#: a pulse front: the leading pulse carries at least this fraction of max |v| (u >= 10 and
#: F = 0: 0.1-0.65; F > 0 with u <= 1: a linear precursor of 4e-4 - 1.2e-2 of it)
FRONT_PULSE_FRACTION = 0.05


def leading_pulse(v: np.ndarray, n0: int) -> tuple[int, int]:
    """(n_f, index of the peak) of the leading pulse of a velocity snapshot v over beads.

    n_f = |n - n0| of the outermost bead (either side) with |v_n| >= FRONT_THRESHOLD max|v|;
    the peak is the largest |v| among the beads with |n - n0| >= n_f - w,
    w = max(10, FRONT_WIDTH n_f): the leading pulse, not the core.
    """
    a = np.abs(v)
    r = np.abs(np.arange(v.size) - n0)
    nf = int(r[a >= FRONT_THRESHOLD * a.max()].max())
    lead = np.flatnonzero(r >= nf - max(10, int(FRONT_WIDTH * nf)))
    return nf, int(lead[np.argmax(a[lead])])


def is_pulse_front(v: np.ndarray, n0: int) -> bool:
    """Is the leading pulse of snapshot v a pulse carrying the motion (its peak >=
    FRONT_PULSE_FRACTION max |v|), rather than a small precursor ahead of a core?"""
    a = np.abs(v)
    return bool(a[leading_pulse(v, n0)[1]] >= FRONT_PULSE_FRACTION * a.max())


def velocity_front(v: np.ndarray, n0: int) -> tuple[int, float]:
    """(n_f, amplitude) of the leading pulse (see leading_pulse) of a velocity snapshot v."""
    nf, k = leading_pulse(v, n0)
    return nf, float(abs(v[k]))


def pulse_width(v: np.ndarray, n0: int) -> int:
    """Full width at half maximum (beads) of the leading pulse of a velocity snapshot v."""
    a = np.abs(v)
    k = leading_pulse(v, n0)[1]
    lo = hi = k
    while lo > 0 and a[lo - 1] >= 0.5 * a[k]:
        lo -= 1
    while hi < a.size - 1 and a[hi + 1] >= 0.5 * a[k]:
        hi += 1
    return hi - lo + 1



def fronts(v: np.ndarray, n0: int) -> dict:
    """The analysis variables front_position, front_amplitude, front_is_pulse, gamma and
    gamma_se of velocity snapshots v (velocity realization, velocity time, bead)."""
    out = {}
    nf = np.zeros(v.shape[:2])
    amp = np.zeros(v.shape[:2])
    pulse = np.zeros(v.shape[:2], np.uint8)
    gam, gse = [], []
    for a in range(v.shape[0]):
        for b in range(v.shape[1]):
            nf[a, b], amp[a, b] = velocity_front(v[a, b], n0)
            pulse[a, b] = is_pulse_front(v[a, b], n0)
        g, s = np.nan, np.nan  # gamma only where every snapshot's front is a pulse
        if v.shape[1] >= 2 and pulse[a].all():
            g, s, _ = fit_power_law(nf[a], amp[a])
        gam.append(g)
        gse.append(s)
    snap = ("velocity_realization", "velocity_time")
    out["front_position"] = (snap, nf, var_attrs(
        "front position n_f = |n - n0| of the outermost bead with "
        f"|du_n/dt| >= {FRONT_THRESHOLD:g} max |du_n/dt| (the leading edge), in sites"))
    out["front_amplitude"] = (snap, amp, var_attrs(
        f"front amplitude: max |du_n/dt| within max(10, {FRONT_WIDTH:g} n_f) sites of the edge "
        "(the leading pulse), normalized velocity delta~ omega_c"))
    out["front_is_pulse"] = (snap, pulse, var_attrs(
        f"1 where the leading pulse carries >= {FRONT_PULSE_FRACTION:g} of max |du_n/dt| (a "
        "pulse front), 0 where it is a small precursor ahead of a localized core"))
    out["gamma"] = (("velocity_realization",), np.array(gam), var_attrs(
        "exponent of amplitude ~ n_f^gamma (OLS), NaN unless every snapshot's front is a pulse"))
    out["gamma_se"] = (("velocity_realization",), np.array(gse),
                       var_attrs("standard error of gamma"))
    return out


def reduce_velocities(ctx: Reduction) -> tuple[dict, dict, dict]:
    """Normalized velocity snapshots, the leading pulse (front position, amplitude) and gamma."""
    ds, n0 = ctx.ds, ctx.n0
    out, coords = {}, {}
    if not ("velocity" in ds and ds.sizes.get("velocity_realization", 0) > 0):
        return out, coords, {}
    v = ds["velocity"].values  # (vr, vt, bead)
    for c in ("velocity_realization", "velocity_time"):
        coords[c] = (c, ds[c].values, dict(ds[c].attrs))
    coords["offset"] = ("offset", ds["bead"].values - n0, var_attrs("n - n0"))
    vmax = np.abs(v).max(axis=2, keepdims=True)
    vmax[vmax == 0] = 1.0
    out["velocity_normalized"] = (("velocity_realization", "velocity_time", "offset"),
                                  v / vmax, var_attrs("du_n/dt / max_n |du_n/dt|"))
    out.update(fronts(v, n0))
    return out, coords, {}

