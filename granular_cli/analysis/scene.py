"""The scenes beyond the paper (docs/SCENES.md): a driven wall's transmission, the energy a
damped chain keeps."""

from __future__ import annotations

import numpy as np

from .context import Reduction
from .numerics import var_attrs


def reduce_transmission(ctx: Reduction) -> tuple[dict, dict, dict]:
    """With a drive: the RMS of each wall's force over the run's second half (late_force_*),
    per realization and their mean with its standard error; the drive's frequency and
    amplitude as attributes.  A sine's RMS is its amplitude / sqrt(2)."""
    ds = ctx.ds
    if "late_force_right" not in ds:
        return {}, {}, {}
    out, attrs = {}, {}
    for side in ("left", "right"):
        F = np.asarray(ds[f"late_force_{side}"].values, dtype=np.float64)
        rms = np.sqrt(np.mean(F * F, axis=1))
        R = rms.size
        out[f"force_rms_{side}"] = (("realization",), rms, var_attrs(
            f"RMS of the {side} wall's force over the run's second half, in units of F"))
        attrs[f"force_rms_{side}_mean"] = float(rms.mean())
        attrs[f"force_rms_{side}_se"] = (float(rms.std(ddof=1) / np.sqrt(R)) if R > 1
                                         else float("nan"))
    attrs["transmission"] = (attrs["force_rms_right_mean"] / attrs["force_rms_left_mean"]
                             if attrs["force_rms_left_mean"] > 0 else float("nan"))
    return out, {}, attrs


def reduce_dissipated(ctx: Reduction) -> tuple[dict, dict, dict]:
    """With dashpots and no drive: <H(t) / H(0)>, the share of the energy the chain keeps.  A
    driven chain starts at rest (H(0) = 0: no share to keep); its balance is in work_in and
    dissipated."""
    ds = ctx.ds
    if "dissipated" not in ds or "energy" not in ds or "work_in" in ds:
        return {}, {}, {}
    H = np.asarray(ds["energy"].values, dtype=np.float64)
    D = np.asarray(ds["dissipated"].values, dtype=np.float64)
    H0 = H[:, :1] + D[:, :1]  # H(0) = H(t) + W_diss(t) at the first sample (no drive)
    left = H / H0
    return ({"energy_left_mean": (("time",), left.mean(axis=0), var_attrs(
                "<H(t) / H(0)>: the share of the initial energy the chain keeps"))},
            {}, {"energy_left_last": float(left[:, -1].mean())})
