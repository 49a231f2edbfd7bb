"""The observables, one module each (docs/DESIGN.md, "Add an observable").

``ROWS`` lists them in the order their variables appear in the run file; the spec's
``observe`` sections, the schedule, the realization driver, the checkpoints, the store, the
resource estimate and the analysis all read them from here, and nothing else names an
observable.  Adding one is a new module and one entry below.
"""

from __future__ import annotations

from typing import Optional


from ..ensemble.schedule import Schedule, log_sample_steps
from .base import Observable, Observation, Variable  # noqa: F401 (the interface)
from .drive import Dissipated, DrivenWall, WallForces
from .dvd import DeviationDistribution
from .excitation import ExcitationAmplitude, ExcitedMode, ExcitedSite
from .gali import Gali
from .gaps import Gaps
from .lyapunov import Lyapunov
from .modes import ModeEnergy, ModeEntropy
from .profiles import Profiles
from .radii import ChainBeads, Radii
from .series import ENERGY_ERROR, Series
from .spacetime import Spacetime
from .status import STATUS_VARIABLES
from .velocities import Velocities
from .walls import Walls, reached as reached_wall

#: the observables, in the order their variables appear in the run file
ROWS = (Series(), Radii(), ChainBeads(), Walls(), Profiles(), Gaps(), Spacetime(), Velocities(), Lyapunov(),
        DeviationDistribution(), Gali(), ExcitedMode(), ExcitedSite(), ExcitationAmplitude(), ModeEnergy(),
        ModeEntropy(), DrivenWall(), WallForces(), Dissipated())


def sections() -> dict:
    """``observe`` section name -> (its pydantic model, the observable), in ROWS order."""
    return {r.section: (r.Section, r) for r in ROWS if r.section is not None}


def active(spec) -> list:
    """The observables the spec asks for."""
    return [r for r in ROWS if r.active(spec)]


def make_schedule(spec, dt: Optional[float] = None) -> Schedule:
    """The observation steps of a spec (``dt``: instead of integration.dt, e.g. for an
    estimate of a dt: auto spec): its log-spaced samples and every active kind."""
    it = spec.integration
    dt = it.dt if dt is None else dt
    n = it.n_steps if dt == it.dt else max(1, int(round(it.t_max / dt)))
    kinds = {}
    for r in active(spec):
        steps = r.schedule_steps(spec, dt, n)
        if steps is not None:
            kinds[r.schedule] = steps
    return Schedule(dt=dt, n_steps=n, samples=log_sample_steps(n, spec.output.points_per_decade),
                    kinds=kinds)


def initial_tangents(rows, spec, chain, realization: int) -> dict:
    """The deviation vectors ``rows`` ask the stepper to carry (tangent dynamics), by the name
    of the observable that asks: {} if none does."""
    out = {}
    for r in rows:
        w = r.initial_tangent(spec, chain, realization)
        if w is not None:
            out[r.name] = w
    return out


def initial_tangent(rows, spec, chain, realization: int):
    """The first deviation vector of initial_tangents, or None."""
    return next(iter(initial_tangents(rows, spec, chain, realization).values()), None)


def all_variables(spec=None) -> dict:
    """name -> Variable of every variable a run file can hold (of ``spec``: those it asks)."""
    out = {}
    for row in ROWS:
        if spec is None or row.active(spec):
            out.update({v.name: v for v in row.variables(spec)})
    out.update({v.name: v for v in STATUS_VARIABLES})
    return out


def not_in_state(spec) -> set:
    """The variables a saved state leaves out (allocated from the chain again on restore)."""
    return {v.name for r in active(spec) if not r.in_state for v in r.variables(spec)}


def realization_dims() -> set:
    """The dimensions that index realizations (the first of every variable)."""
    return {v.dims[0] for v in all_variables().values()}


__all__ = ["ENERGY_ERROR", "ROWS", "STATUS_VARIABLES", "Observable", "Observation", "Variable",
           "active", "all_variables", "initial_tangent", "initial_tangents", "make_schedule", "not_in_state",
           "reached_wall", "realization_dims", "sections"]
