"""The time step: ``dt: auto`` (the largest candidate whose pilot run stays under the energy
tolerance) and the check of a given dt against the method's linear stability limit for the
stiffest realization of the chain."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .. import observe
from ..interface.spec import RunSpec, SpecError

#: dt: auto tries these (largest first) and keeps the largest whose pilot passes
DT_CANDIDATES = (1.0, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1, 0.075, 0.05, 0.03, 0.02, 0.01, 0.005, 0.002,
                 0.001)
PILOT_T_MAX = 500.0  # pilot length (normalized time), or t_max if shorter
PILOT_SAFETY = 0.5  # the pilot's largest energy error must stay below safety * tolerance
STABILITY_CHECK_REALIZATIONS = 1000  # realizations screened for the stiffest chain


@dataclass(frozen=True)
class DtChoice:
    dt: float
    pilot_t_max: float
    pilot_error: float
    tried: tuple  # (dt, pilot error) pairs, largest dt first


def resolve_dt(spec: RunSpec) -> tuple[RunSpec, Optional[DtChoice]]:
    """For ``dt: auto``, pick the largest candidate dt whose pilot run stays under tolerance.

    Pilot: realization 0 of the spec up to min(t_max, PILOT_T_MAX), largest energy error over
    the log-spaced samples must be <= PILOT_SAFETY * energy_tolerance (a pilot that blows up
    fails).  Candidates beyond the method's linear stability limit for the chain are skipped.
    Returns the spec with the chosen dt (unchanged if dt is a number) and the choice.
    """
    it = spec.integration
    if it.dt != "auto":
        return spec, None
    from ..physics.initial import initial_state, make_chain
    from ..ensemble.realization import run_realization
    from ..numerics.stability import dt_limit

    tol = it.energy_tolerance
    t_pilot = min(it.t_max, PILOT_T_MAX)
    chain = make_chain(spec, 0)
    lim = dt_limit(chain, initial_state(spec, chain)[0], it.method)
    tried = []
    for dt in DT_CANDIDATES:
        if dt > t_pilot or (lim is not None and dt > lim.dt_unstable):
            continue
        pilot = spec.model_copy(deep=True)
        pilot.integration.dt = dt
        pilot.integration.t_max = t_pilot
        pilot.integration.retries = 0  # the pilot judges this dt, not a halved one
        pilot.observe = type(spec.observe)()
        with np.errstate(all="ignore"):
            r = run_realization(pilot, 0)
        err = float(np.nanmax(r[observe.ENERGY_ERROR])) if np.isnan(r["blow_up_time"]) else np.inf
        tried.append((dt, err))
        if np.isfinite(err) and err <= PILOT_SAFETY * tol:
            break
    else:
        raise ValueError(f"dt: auto found no dt >= {DT_CANDIDATES[-1]} with a pilot energy error "
                         f"<= {PILOT_SAFETY * tol:g}; give integration.dt explicitly")
    chosen = spec.model_copy(deep=True)
    chosen.integration.dt = dt
    if chosen.integration.t_max < dt:
        chosen.integration.t_max = dt
    return chosen, DtChoice(dt, t_pilot, err, tuple(tried))


def stiffest_realization(spec: RunSpec) -> int:
    """The realization (of the first STABILITY_CHECK_REALIZATIONS) with the largest Gershgorin
    bound on its highest frequency at the initial state: the one that limits dt."""
    from ..physics.initial import initial_state, make_chain
    from ..numerics.stability import gershgorin_omega

    best, worst = 0, -1.0
    for i in range(min(spec.ensemble.realizations, STABILITY_CHECK_REALIZATIONS)):
        chain = make_chain(spec, i)
        w = gershgorin_omega(chain, initial_state(spec, chain)[0])
        if w > worst:
            best, worst = i, w
    return best


def check_time_step(spec: RunSpec) -> list[str]:
    """Refuse (SpecError) a dt beyond the method's linear stability limit for the stiffest
    realization of the chain at its initial state; warn if dt is past the guaranteed-stable
    bound.
    """
    from ..physics.initial import initial_state, make_chain
    from ..numerics.stability import dt_limit

    if spec.integration.dt == "auto":
        return []
    i = stiffest_realization(spec)
    chain = make_chain(spec, i)
    u, _ = initial_state(spec, chain)
    lim = dt_limit(chain, u, spec.integration.method)
    if lim is None:
        return []
    dt = spec.integration.dt
    if dt > lim.dt_unstable:
        raise SpecError(f"integration.dt: {dt:g} is beyond the linear stability limit of "
                        f"{lim.method} for this chain (realization {i} unstable above dt = "
                        f"{lim.dt_unstable:.3g}: {lim.describe()}); use dt < {lim.dt_safe:.3g}, "
                        f"and well below it for accuracy")
    if dt > lim.dt_safe:
        return [f"integration.dt: {dt:g} is close to the linear stability limit of {lim.method} "
                f"(stable below {lim.dt_safe:.3g}, unstable above {lim.dt_unstable:.3g})"]
    return []
