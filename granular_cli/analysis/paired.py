"""Two runs of the same chains compared pairwise (docs/ANALYSIS.md): beta_a - beta_b with a
bootstrap band that resamples the realizations of both together."""

from __future__ import annotations

from typing import Optional

import numpy as np
import xarray as xr

from ..interface.errors import AnalysisError
from ..interface.names import DEFAULT_POINTS_PER_DECADE
from .context import AnalysisParams
from .numerics import (beta_curve, bootstrap_band, centred_index, half_window_points,
                       time_average)
from .reduce import _not_blown_up, check_run


def paired_beta_difference(t: np.ndarray, log10_m2_a: np.ndarray, log10_m2_b: np.ndarray,
                           points_per_decade: int, params: AnalysisParams
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(log10 t grid, beta_a - beta_b, its band low, high) for two ensembles of the same chains.

    Row i of both arrays must be the same realization (the same chain: compare_paired checks
    their chain hashes), run two ways (two kinds of excitation, two amplitudes), sampled at the same times
    t.  The bootstrap resamples the rows of both together (one index draw for both), so
    whatever the two runs share chain by chain cancels in the difference: where their
    chain-to-chain variations are positively correlated, its band is narrower than the two
    bands of ``bootstrap_beta`` taken as independent.
    """
    if log10_m2_a.shape != log10_m2_b.shape:
        raise AnalysisError(f"paired ensembles differ in shape: {log10_m2_a.shape} and "
                            f"{log10_m2_b.shape} (realizations, times); both need the same")
    sm = params.smoothing_decades
    x, beta_a = beta_curve(t, log10_m2_a.mean(axis=0), points_per_decade, sm)
    beta_b = beta_curve(t, log10_m2_b.mean(axis=0), points_per_decade, sm)[1]
    lo, hi = bootstrap_band(log10_m2_a.shape[0], params, lambda idx: (
        beta_curve(t, log10_m2_a[idx].mean(axis=0), points_per_decade, sm)[1]
        - beta_curve(t, log10_m2_b[idx].mean(axis=0), points_per_decade, sm)[1]))
    return x, beta_a - beta_b, lo, hi


def compare_paired(ds_a: xr.Dataset, ds_b: xr.Dataset, params: Optional[AnalysisParams] = None,
                   names: tuple[str, str] = ("a", "b")) -> dict:
    """beta_a - beta_b of two run Datasets of the same chains, with its paired bootstrap band,
    at t_max (one-sided, as ``beta_last``) and where the centred fits last apply (as
    ``beta_centered``).

    The runs must hold the same chains (``check_same_chains``: each realization's chain hash,
    whatever the specs say), the realization indices and the
    sample times (so dt, t_max and output.points_per_decade too: of the amplitude map's
    points, the two kinds pair at 9 of the 13 grid amplitudes and at the two `_cross` ones; at
    0.215, 0.464, 46.4 and 100 their dt differ); a realization that blew up in either is left
    out of both.  Returns a dict: ``realizations`` (how many were paired), ``t_last``,
    ``diff_last``, ``diff_last_ci``, ``t_centered``, ``diff_centered``, ``diff_centered_ci``
    (beta); ``pstar_a``, ``pstar_b``, ``pstar_diff``, ``pstar_diff_ci`` (<P>*: each chain's P
    averaged over [t_max / 2, t_max], the difference of the means with the band of the same
    paired bootstrap); where both runs have tangent dynamics, the same of log10 Lambda(t_max)
    (``log10_lyapunov_*``, over the chains with Lambda > 0 in both).
    """
    import yaml

    p = params or AnalysisParams()
    for ds, name in ((ds_a, names[0]), (ds_b, names[1])):
        check_run(ds, name, verb="compare")
    sa, sb = yaml.safe_load(ds_a.attrs["spec"]), yaml.safe_load(ds_b.attrs["spec"])
    ra, rb = ds_a["realization"].values, ds_b["realization"].values
    if not np.array_equal(ra, rb):
        k = next((i for i in range(min(ra.size, rb.size)) if ra[i] != rb[i]), min(ra.size, rb.size))
        first = (f"realization {ra[k]} against {rb[k]} at position {k}"
                 if k < min(ra.size, rb.size) else f"{ra.size} against {rb.size} realizations")
        raise AnalysisError(f"{names[0]} and {names[1]} hold different realizations ({first}); "
                            f"pairing needs the same indices")
    check_same_chains(ds_a, ds_b, names)
    t = ds_a["time"].values.astype(np.float64)
    if not np.array_equal(t, ds_b["time"].values):
        ia, ib = sa["integration"], sb["integration"]
        raise AnalysisError(f"{names[0]} and {names[1]} have different sample times (dt "
                            f"{ia.get('dt')} against {ib.get('dt')}, t_max {ia.get('t_max')} "
                            f"against {ib.get('t_max')}); pairing needs the same dt, t_max and "
                            f"points_per_decade")
    ok = _not_blown_up(ds_a) & _not_blown_up(ds_b)
    ok &= np.all(ds_a["m2"].values > 0, axis=1) & np.all(ds_b["m2"].values > 0, axis=1)
    need = max(2, p.min_realizations_bootstrap)
    if ok.sum() < need:
        raise AnalysisError(f"only {int(ok.sum())} realization(s) usable in both; a paired "
                            f"band needs at least {need}")
    ppd = int(sa.get("output", {}).get("points_per_decade", DEFAULT_POINTS_PER_DECADE))
    x, d, lo, hi = paired_beta_difference(t, np.log10(ds_a["m2"].values[ok]),
                                          np.log10(ds_b["m2"].values[ok]), ppd, p)
    kc = centred_index(x.size, half_window_points(x, p.smoothing_decades))
    out = {"realizations": int(ok.sum()),
           "t_last": float(10 ** x[-1]), "diff_last": float(d[-1]),
           "diff_last_ci": (float(lo[-1]), float(hi[-1])),
           "t_centered": float(10 ** x[kc]), "diff_centered": float(d[kc]),
           "diff_centered_ci": (float(lo[kc]), float(hi[kc]))}
    # <P>*: each chain's P time-averaged over [t_max / 2, t_max], as the analysis's <P>*
    pa, pb = (time_average(t, ds["participation"].values[ok], 0.5 * t[-1], t[-1])
              for ds in (ds_a, ds_b))
    out.update(_paired_mean("pstar", pa, pb, p))
    if "lyapunov" in ds_a and "lyapunov" in ds_b:  # <log10 Lambda(t_max)>, chains with Lambda > 0
        la, lb = ds_a["lyapunov"].values[ok, -1], ds_b["lyapunov"].values[ok, -1]
        pos = (la > 0) & (lb > 0)
        if pos.sum() >= need:
            out.update(_paired_mean("log10_lyapunov", np.log10(la[pos]), np.log10(lb[pos]), p))
    return out


def check_same_chains(ds_a: xr.Dataset, ds_b: xr.Dataset, names: tuple[str, str]) -> None:
    """AnalysisError (one line) unless row k of both runs is the same chain, for every k: their
    ``chain_hash`` equal (the beads' radii, masses and Hertz constants, physics/chain.py), or
    for rows that record none (a file, or the rows of a grown file, from before chain_hash),
    their ``radii`` equal.  Whatever the two specs say of seed, N
    and alpha: two chains of equal spec may differ (excitation.overlap turns them; a kind of
    chain draws more than radii), two of unequal spec may not."""
    from ..observe.radii import CHAIN_HASH, NO_HASH

    ra = ds_a["realization"].values
    R = ra.size
    ha, hb = (ds[CHAIN_HASH].values if CHAIN_HASH in ds else np.full(R, NO_HASH)
              for ds in (ds_a, ds_b))
    known = (ha != NO_HASH) & (hb != NO_HASH)  # rows from before chain_hash: their radii
    differ = np.flatnonzero(known & (ha != hb))
    what = "chain hash"
    if not differ.size and not known.all():
        xa, xb = ds_a["radii"].values, ds_b["radii"].values
        if xa.shape != xb.shape:
            raise AnalysisError(f"{names[0]} and {names[1]} are not the same chains: "
                                f"{xa.shape[1] - 2} against {xb.shape[1] - 2} beads; pairing "
                                f"needs the same chains")
        differ = np.flatnonzero(~known & np.any(xa != xb, axis=1))
        what = "radii"
    if differ.size:
        raise AnalysisError(f"{names[0]} and {names[1]} are not the same chains: realization "
                            f"{ra[differ[0]]} has another {what} ({differ.size} of {ra.size} "
                            f"differ); pairing needs the same chains")


def _paired_mean(name: str, a: np.ndarray, b: np.ndarray, params: AnalysisParams) -> dict:
    """<a>, <b>, <a> - <b> and its paired bootstrap band (one index draw for both), for one
    number per chain: keys name_a, name_b, name_diff, name_diff_ci."""
    d = a - b
    lo, hi = bootstrap_band(d.size, params, lambda idx: d[idx].mean())
    return {f"{name}_a": float(a.mean()), f"{name}_b": float(b.mean()),
            f"{name}_diff": float(d.mean()), f"{name}_diff_ci": (float(lo), float(hi))}

