"""Mode space (docs/MODES.md): for a run with ``observe.modes``, <xi>(t) with its bootstrap
band and the time of equipartition, and the mean modal energy shares against frequency; for a
modes file (``granchain modes``), the density of states, <P_k> and the localization length
against frequency, with bootstrap bands over realizations."""

from __future__ import annotations

import datetime as _dt
from typing import Optional

import numpy as np
import xarray as xr

from ..interface.errors import AnalysisError
from ..physics.modes import XI_EQUIPARTITION  # e^(gamma - 1), thermal equipartition for large N
from .context import AnalysisParams, Reduction
from .numerics import REDUCE_BLOCK_BYTES, band_variables, bootstrap_band, var_attrs

#: equipartition is reached when <xi> first reaches XI_EQUIPARTITION (1 - this)
EQUIPARTITION_TOLERANCE = 0.05
#: frequency bins of the density of states and of the binned <P_k>, <l_k>
FREQUENCY_BINS = 60


def first_reaching(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """The first time t_j with y_j >= level (the sample itself, no interpolation); NaN if
    none."""
    hit = np.flatnonzero(np.asarray(y) >= level)
    return float(t[hit[0]]) if hit.size else float("nan")


def reduce_mode_fraction(ctx: Reduction) -> tuple[dict, dict, dict]:
    """<xi>(t) with its bootstrap band, <S>(t), and the time of equipartition: the first sample
    at which <xi> reaches e^(gamma-1) (1 - EQUIPARTITION_TOLERANCE); the band's edges reaching
    it give the earliest and latest times the ensemble allows."""
    ds, p, t = ctx.ds, ctx.p, ctx.t
    if "mode_fraction" not in ds:
        return {}, {}, {}
    xi = np.asarray(ds["mode_fraction"].values, dtype=np.float64)
    S = np.asarray(ds["spectral_entropy"].values, dtype=np.float64)
    mean = xi.mean(axis=0)
    out = {"mode_fraction_mean": (("time",), mean, var_attrs(
               "<xi> over realizations, xi = e^S / N the effective fraction of modes")),
           "spectral_entropy_mean": (("time",), S.mean(axis=0), var_attrs(
               "<S> over realizations, S = -sum_k eps_k ln eps_k"))}
    level = XI_EQUIPARTITION * (1 - EQUIPARTITION_TOLERANCE)
    attrs = {"equipartition_level": level,
             "equipartition_time": first_reaching(t, mean, level)}
    if p.n_bootstrap > 0 and ctx.R > 1:
        lo, hi = bootstrap_band(ctx.R, p, lambda idx: xi[idx].mean(axis=0))
        out.update(band_variables("mode_fraction", "<xi>", "time", lo, hi, p.confidence))
        attrs.update(equipartition_time_earliest=first_reaching(t, hi, level),
                     equipartition_time_latest=first_reaching(t, lo, level))
    return out, {}, attrs


def reduce_mode_energy(ctx: Reduction) -> tuple[dict, dict, dict]:
    """N <eps_k> at every mode time (eps_k = E_k / sum E: 1 for every k at equipartition, N
    for the one mode of a single-mode state) and <omega_k> over realizations; read in blocks
    (bounded memory).  Where the excited mode (excited_mode) differs between realizations, an
    average by mode index mixes different modes, so the shares are also averaged by frequency:
    mode_energy_share_of_frequency, the mean of N eps_k over the modes in each of
    FREQUENCY_BINS equal bins from 0 to the largest omega_k, then over realizations."""
    ds = ctx.ds
    if "mode_energy" not in ds:
        return {}, {}, {}
    var = ds["mode_energy"]
    R, T, N = var.shape
    omega = np.asarray(ds["mode_frequency"].values, dtype=np.float64)
    by_frequency = ("excited_mode" in ds
                    and np.unique(np.asarray(ds["excited_mode"].values)).size > 1)
    edges = np.linspace(0.0, float(omega.max()) * (1 + 1e-12), FREQUENCY_BINS + 1)
    block = max(1, REDUCE_BLOCK_BYTES // max(1, 8 * T * N))
    acc = np.zeros((T, N))
    binned_sum = np.zeros((T, FREQUENCY_BINS))
    binned_count = np.zeros((T, FREQUENCY_BINS))
    for k in range(0, R, block):
        E = np.asarray(var.isel(realization=slice(k, k + block)).values, dtype=np.float64)
        shares = E / E.sum(axis=2, keepdims=True)
        acc += shares.sum(axis=0)
        if by_frequency:
            for j in range(T):
                rows = _binned(N * shares[:, j], omega[k:k + block], edges)
                binned_sum[j] += np.nansum(rows, axis=0)
                binned_count[j] += np.isfinite(rows).sum(axis=0)
    share = N * acc / R
    w = omega.mean(axis=0)
    out = {"mode_energy_share_mean": (("mode_time", "mode"), share, var_attrs(
               "N <E_k / sum E> over realizations: 1 at equipartition")),
           "mode_frequency_mean": (("mode",), w, var_attrs(
               "<omega_k> over realizations, in units of the normalized frequency omega_c"))}
    coords = {"mode_time": ("mode_time", ds["mode_time"].values, var_attrs(
                  "time of the modal energies" + ctx.IN_T, ctx.T)),
              "mode": ("mode", ds["mode"].values, var_attrs("normal mode index k"))}
    if by_frequency:
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(binned_count > 0, binned_sum / binned_count, np.nan)
        out["mode_energy_share_of_frequency"] = (
            ("mode_time", "mode_frequency_bin"), mean, var_attrs(
                "N E_k / sum E averaged over the modes of each frequency bin, then over the "
                "realizations with a mode in it (NaN: none): 1 at equipartition"))
        coords["mode_frequency_bin"] = ("mode_frequency_bin", 0.5 * (edges[1:] + edges[:-1]),
                                        var_attrs("centre of the frequency bin, in units of "
                                                  "the normalized frequency omega_c"))
    return out, coords, {}


# -- a modes file ------------------------------------------------------------------------------

def _binned(values: np.ndarray, w: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Per realization (rows), the mean of ``values`` over the modes in each frequency bin
    (NaN where a bin holds none)."""
    R, nb = w.shape[0], edges.size - 1
    out = np.full((R, nb), np.nan)
    for r in range(R):
        b = np.clip(np.searchsorted(edges, w[r], side="right") - 1, 0, nb - 1)
        n = np.bincount(b, minlength=nb)
        s = np.bincount(b, weights=values[r], minlength=nb)
        with np.errstate(invalid="ignore"):
            out[r] = np.where(n > 0, s / np.maximum(n, 1), np.nan)
    return out


def _mean_band(name, what, rows, p, R, units="1"):
    """The mean over realizations (rows; NaN left out) and its bootstrap band."""
    with np.errstate(invalid="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            mean = np.nanmean(rows, axis=0)
            out = {f"{name}_mean": (("frequency_bin",), mean, var_attrs(what, units))}
            if p.n_bootstrap > 0 and R >= p.min_realizations_bootstrap:
                lo, hi = bootstrap_band(R, p, lambda idx: np.nanmean(rows[idx], axis=0))
                out.update(band_variables(name, what, "frequency_bin", lo, hi, p.confidence))
    return out


#: in a periodic chain's spectrum, two consecutive frequencies more than this factor times the
#: median spacing apart bound a gap (inside a band of a dimer the spacing stays within 3.3
#: medians, its largest where the acoustic branch starts: measured at N = 200 and 2000) ...
GAP_SPACING_FACTOR = 8.0
#: ... and a cluster of fewer modes than this between two bands is a mode in the gap (held by a
#: surface or a defect), not a band
MIN_BAND_MODES = 3


#: a mode whose participation number is below this fraction of N is localized (a surface or
#: defect mode): in a periodic chain it belongs to no band (the bands' modes are extended,
#: P ~ 2N/3)
LOCALIZED_FRACTION = 0.1


def band_gaps(w: np.ndarray, P: Optional[np.ndarray] = None) -> tuple[list, int]:
    """([(top of a band, bottom of the next), ...], how many modes lie in those gaps) of one
    realization's frequencies: the bands are the runs of at least MIN_BAND_MODES frequencies
    whose consecutive spacings stay within GAP_SPACING_FACTOR median spacings.  With the
    modes' participation numbers ``P``, the localized ones (P < LOCALIZED_FRACTION N) are set
    aside first: a surface mode next to a band's edge is no part of it."""
    w = np.asarray(w, dtype=np.float64)
    lone = np.zeros(w.size, bool) if P is None else np.asarray(P) < LOCALIZED_FRACTION * w.size
    band_w = np.sort(w[~lone])
    d = np.diff(band_w)
    cut = np.flatnonzero(d > GAP_SPACING_FACTOR * np.median(d))
    runs = np.split(band_w, cut + 1)
    bands = [r for r in runs if r.size >= MIN_BAND_MODES]
    gaps = [(float(a[-1]), float(b[0])) for a, b in zip(bands[:-1], bands[1:])]
    inside = [x for r in runs if r.size < MIN_BAND_MODES for x in r] + list(w[lone])
    return gaps, int(sum(any(lo < x < hi for lo, hi in gaps) for x in inside))


def _gap_variables(w: np.ndarray, P: np.ndarray) -> dict:
    """A periodic chain's gaps (band_gaps) in each realization, NaN-padded, and their means."""
    found = [band_gaps(row, p) for row, p in zip(w, P)]
    G = max(len(g) for g, _ in found)
    low, high = np.full((len(found), G), np.nan), np.full((len(found), G), np.nan)
    for r, (gaps, _) in enumerate(found):
        for j, (a, b) in enumerate(gaps):
            low[r, j], high[r, j] = a, b
    with np.errstate(invalid="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            lo_mean, hi_mean = np.nanmean(low, axis=0), np.nanmean(high, axis=0)
    what = "the band below the gap's top frequency"
    return {"gap_low": (("realization", "band_gap"), low, var_attrs(
                f"{what} (a periodic chain; NaN: fewer gaps in this realization), normalized "
                f"frequency")),
            "gap_high": (("realization", "band_gap"), high, var_attrs(
                "the band above the gap's bottom frequency, normalized frequency")),
            "gap_low_mean": (("band_gap",), lo_mean, var_attrs("<gap_low> over realizations")),
            "gap_high_mean": (("band_gap",), hi_mean, var_attrs("<gap_high> over realizations")),
            "gap_modes": (("realization",), np.array([n for _, n in found]), var_attrs(
                "modes lying in the gaps (held by a surface or a defect)"))}


def analyze_modes(ds: xr.Dataset, params: Optional[AnalysisParams] = None,
                  name: str = "modes") -> xr.Dataset:
    """The analysis of a modes file: the density of states g(omega) (normalized: its integral
    is 1), <P_k> and <l_k> binned in frequency (FREQUENCY_BINS equal bins from 0 to the
    largest omega), each with a bootstrap band over realizations, and <omega_k>, <P_k>, <l_k>
    per mode index."""
    from .._version import __version__

    p = params or AnalysisParams()
    if "frequency" not in ds or "mode_participation" not in ds:
        raise AnalysisError(f"{name} is not a granchain modes file (make one with granchain "
                            f"modes)")
    w = np.asarray(ds["frequency"].values, dtype=np.float64)
    P = np.asarray(ds["mode_participation"].values, dtype=np.float64)
    ell = np.asarray(ds["localization_length"].values, dtype=np.float64)
    R, N = w.shape
    edges = np.linspace(0.0, float(w.max()) * (1 + 1e-12), FREQUENCY_BINS + 1)
    width = np.diff(edges)
    dos = np.stack([np.histogram(w[r], edges)[0] / (N * width) for r in range(R)])
    out = {}
    out.update(_mean_band("density_of_states", "density of states g(omega), integral 1 (per "
                          "unit normalized frequency)", dos, p, R))
    out.update(_mean_band("participation_of_frequency", "<P_k> of the modes in the bin, in "
                          "sites", _binned(P, w, edges), p, R))
    out.update(_mean_band("localization_length_of_frequency", "<l_k> of the modes in the bin, "
                          "in sites", _binned(ell, w, edges), p, R))
    for key, v, what in (("frequency", w, "<omega_k>, normalized frequency"),
                         ("mode_participation", P, "<P_k>, in sites"),
                         ("localization_length", ell, "<l_k>, in sites")):
        out[f"{key}_mean"] = (("mode",), v.mean(axis=0), var_attrs(f"{what} over realizations"))
    if ds.attrs.get("beads") == "periodic":  # bands and gaps (docs/MODES.md)
        out.update(_gap_variables(w, P))
    coords = {"frequency_bin": ("frequency_bin", 0.5 * (edges[1:] + edges[:-1]), var_attrs(
                  "centre of the frequency bin, normalized frequency omega / omega_c")),
              "mode": ("mode", np.arange(1, N + 1), var_attrs("normal mode index k"))}
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    attrs = dict(ds.attrs)
    before = str(attrs.get("history", "")).rstrip("\n")
    line = f"{now} granchain {__version__} analyze modes {name}"
    attrs.update(title="granchain modes analysis", source_run=name, creation_time=now,
                 history=f"{before}\n{line}" if before else line, realizations_used=R,
                 frequency_bin_width=float(width[0]),
                 label=f"alpha={attrs.get('alpha', '?')}, N={N}")
    return xr.Dataset(out, coords=coords, attrs=attrs)
