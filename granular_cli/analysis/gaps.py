"""Gap probabilities (docs/ANALYSIS.md, "Gaps"): the fraction of realizations whose contact n
(between beads n-1 and n) is open at each gap time, ever open, and open near n0 by time t."""

from __future__ import annotations

import numpy as np

from .context import Reduction
from .numerics import mean_over_realizations, var_attrs

#: the contacts "near n0" of the gap summary: |n - n0| <= GAP_NEAR (n between beads n-1, n)
GAP_NEAR = 4


def reduce_gaps(ctx: Reduction) -> tuple[dict, dict, dict]:
    """The fraction of realizations whose contact n is open, at each gap time (from t = 0);
    the fraction in which it was ever open; of those with a gap near n0 by each time."""
    ds, n0, T, IN_T = ctx.ds, ctx.n0, ctx.T, ctx.IN_T
    out, coords = {}, {}
    if "gap_open" not in ds:
        return out, coords, {}
    coords["gap_time"] = ("gap_time", ds["gap_time"].values, var_attrs("time" + IN_T, T))
    coords["contact"] = ("contact", ds["contact"].values, var_attrs("contact n"))
    coords["contact_offset"] = ("contact", ds["contact"].values - n0 - 0.5,
                                var_attrs("contact position n - 1/2 - n0"))
    prob = mean_over_realizations(ds["gap_open"])
    out["gap_probability"] = (("gap_time", "contact"), prob,
                              var_attrs("fraction of realizations whose contact n is open"))
    attrs = {"gap_near_contacts": f"|n - n0| <= {GAP_NEAR}"}
    tg = ds["gap_time"].values
    n0_col = np.flatnonzero(ds["contact"].values == n0)
    if tg.size and tg[0] == 0 and n0_col.size:
        attrs["gap_open_t0_n0"] = float(prob[0, n0_col[0]])
    if "gap_ever_open" not in ds:  # run files from before version 0.3
        return out, coords, attrs
    out["gap_ever_probability"] = (("contact",), mean_over_realizations(ds["gap_ever_open"]),
                                   var_attrs("fraction of realizations in which contact n was "
                                             "ever open (checked before every kick)"))
    first = ds["gap_first_open_time"].values  # (realization, contact): R x 2 half_width
    near = np.abs(ds["contact"].values - n0) <= GAP_NEAR
    f = np.where(np.isnan(first), np.inf, first)  # never open: inf
    first_any, first_near = f.min(axis=1), f[:, near].min(axis=1)
    out["gap_opened_fraction"] = (("gap_time",), (first_near[None, :] <= tg[:, None]).mean(axis=1),
                                  var_attrs("fraction of realizations in which a contact with "
                                            f"|n - n0| <= {GAP_NEAR} was open at some kick by "
                                            "time t"))
    attrs["gap_ever_near"] = float(np.isfinite(first_near).mean())
    attrs["gap_ever_any"] = float(np.isfinite(first_any).mean())
    attrs["gap_ever_any_contacts"] = (f"{int(ds['contact'].values[0])} .. "
                                      f"{int(ds['contact'].values[-1])} (every observed contact)")
    return out, coords, attrs
