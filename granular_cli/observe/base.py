"""What every observable shares: the netCDF variable it declares, the state it records from,
and the base class of an observable (its life cycle in a run, from spec to reducers).

An observable is one module of this package holding everything about it: the ``observe``
section of the spec that asks for it (a pydantic model, None: always recorded) and its cross
checks, its schedule (the steps it records at), its arrays for one realization (``allocate``),
what it takes from the state at one of its steps (``record``), the netCDF variables and
coordinates it declares, what its arrays weigh for the resource estimate (``part_bytes``,
``work_bytes``) and the analysis functions that reduce it (``reducers``).  The realization
driver, the checkpoints, the store and the resource estimate read only these declarations.

This package is light (numpy and pydantic): the kernels a row records with (measures.py) and its
reducers (analysis/) are imported when they are used.  Definitions of every quantity:
docs/MODEL.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

#: units (UDUNITS): the normalized quantities are dimensionless; the words go to long_name
NORMALIZED_TIME = "1"
NORMALIZED_ENERGY = "1"
NORMALIZED_VELOCITY = "1"
#: appended to the long_name of a variable in normalized units
IN_TIME = ", normalized time omega_c t (seconds: times time_unit_s)"
IN_ENERGY = ", normalized energy (joules: times energy_unit_J)"
IN_VELOCITY = ", normalized velocity in delta~ omega_c (m/s: times length_unit_m / time_unit_s)"


def num(x: float) -> str:
    """A constant as written in the docs: 1e-8, 0.1, 5."""
    return f"{x:g}".replace("e-0", "e-").replace("e+0", "e+")


@dataclass(frozen=True)
class Variable:
    """A netCDF variable of the run file: one array per realization, stacked.  ``fill``: the
    value of a per-realization scalar for a realization whose part does not hold it."""

    name: str
    dims: tuple  # the first is the realization dimension
    units: str
    long_name: str
    dtype: type = np.float64
    fill: float = np.nan


class Observation:
    """The state of one realization at one observation step, with what several observables
    share computed once: the bead energies E_n and their moments."""

    def __init__(self, spec, chain, u, p, H: float, error: float, t: float, E: np.ndarray,
                 tangent=None, work: float = 0.0, dissipated: float = 0.0,
                 tangents: Optional[dict] = None):
        from ..numerics.measures import energies

        self.spec, self.chain, self.u, self.p, self.n0 = spec, chain, u, p, spec.site
        self.H, self.error, self.t = H, error, t
        self.E = energies(chain, u, p, E)
        # every observable's deviation vectors by its name (a Tangent, a TangentSet), and
        # observe.lyapunov's one vector (tangents.Tangent) as ``tangent``
        self.tangents = tangents if tangents is not None else (
            {} if tangent is None else {"lyapunov": tangent})
        self.tangent = tangent if tangent is not None else self.tangents.get("lyapunov")
        self.work = work  # a driven wall's work on the chain so far, W_in
        self.dissipated = dissipated  # what the dashpots took so far, W_diss
        self._moments = None

    @property
    def moments(self) -> tuple[float, float, float]:
        """(sum_n E_n, m2 about n0, P) over beads 1..N."""
        if self._moments is None:
            from ..numerics.measures import energy_moments
            self._moments = energy_moments(self.E, self.n0, 1, self.chain.N)
        return self._moments


class Observable:
    """One observable.  Subclasses set the class attributes and override what they need."""

    name = ""
    section: Optional[str] = None  # spec.observe.<section> that asks for it; None: always
    #: its arrays change as the realization runs and go into a saved state; False: set once by
    #: ``allocate`` (from the chain), rebuilt there when a saved state is restored
    in_state = True
    Section = None  # the pydantic model of that section (sections.Section)
    dump_when_absent = True  # False: an absent section is left out of the spec's text and hash
    schedule: Optional[str] = None  # the Schedule kind of its steps; None: records nothing
    size_key: Optional[str] = None  # the spec key to change to make it smaller (resources)

    # -- the spec ---------------------------------------------------------------------------
    def check(self, spec) -> None:
        """Cross checks of its section against the rest of the spec (ValueError, one line)."""

    def active(self, spec) -> bool:
        """Does the spec ask for this observable at all?"""
        return self.section is None or getattr(spec.observe, self.section) is not None

    def realizations(self, spec) -> Optional[list]:
        """The realizations that record it: those its section lists (``realizations``), or
        None (every one)."""
        sec = getattr(spec.observe, self.section, None) if self.section else None
        which = getattr(sec, "realizations", None)
        return None if which is None else list(which)

    def wanted(self, spec, realization: int) -> bool:
        which = self.realizations(spec)
        return self.active(spec) and (which is None or realization in which)

    # -- the schedule -----------------------------------------------------------------------
    def schedule_steps(self, spec, dt: float, n_steps: int) -> Optional[np.ndarray]:
        """The steps of its own schedule kind (None: it records at a kind another declares,
        e.g. the log-spaced samples)."""
        return None

    def steps(self, sched) -> np.ndarray:
        return sched.of(self.schedule) if self.schedule else np.zeros(0, np.int64)

    # -- one realization --------------------------------------------------------------------
    def variables(self, spec) -> tuple:
        return ()

    def shapes(self, spec, sched) -> dict:
        """name -> shape of one realization's array (a per-realization scalar: ())."""
        return {}

    def allocate(self, spec, sched, chain) -> dict:
        """One realization's arrays, before the first step."""
        shapes = self.shapes(spec, sched)
        return {v.name: np.zeros(shapes.get(v.name, ()), v.dtype) for v in self.variables(spec)}

    def start(self, spec, out: dict, chain, u: np.ndarray, p: np.ndarray) -> None:
        """Set what the initial state (u, p) gives, once ``allocate`` has made the arrays."""

    def record(self, obs: Observation, out: dict, j: int) -> None:
        """Record the state at the j-th step of its schedule."""

    def watch(self, spec) -> Optional[np.ndarray]:
        """Consecutive contacts to check for an opening before every kick (None: none)."""
        return None

    def watched(self, out: dict, first_open: np.ndarray, dt: float) -> None:
        """Record the watch: first_open[j] = steps done before the step in which contact j
        was first seen open, -1 if never (stepper.Stepper.watch)."""

    def unwatched(self, out: dict, dt: float) -> np.ndarray:
        """first_open back from what ``watched`` recorded (a resumed realization)."""
        return np.zeros(0, np.int64)

    def initial_tangent(self, spec, chain, realization: int):
        """The deviation vectors (a tangents.Tangent or TangentSet) the stepper should carry
        along with the orbit by the tangent map, or None: tangent dynamics only where an
        observable asks for it.  The observation hands them back by this observable's name
        (Observation.tangents)."""
        return None

    # -- the run file -----------------------------------------------------------------------
    def coords(self, spec, sched, present) -> dict:
        """Coordinates its variables need: name -> (dim, values, long_name, units)."""
        return {}

    # -- the resource estimate --------------------------------------------------------------
    def part_bytes(self, spec, sched) -> int:
        """Bytes of one recording realization's arrays (its share of a checkpoint part)."""
        shapes = self.shapes(spec, sched)
        return int(sum(np.dtype(v.dtype).itemsize * int(np.prod(shapes.get(v.name, ())))
                       for v in self.variables(spec)))

    def work_bytes(self, spec) -> int:
        """Bytes a worker holds for it besides its arrays while a realization runs (e.g. a
        deviation vector), also saved in a realization's state."""
        return 0

    def largest_variable_bytes(self, spec, sched) -> int:
        """The largest of its variables in one realization (the assembly holds a few)."""
        shapes = self.shapes(spec, sched)
        return max((np.dtype(v.dtype).itemsize * int(np.prod(shapes.get(v.name, ())))
                    for v in self.variables(spec)), default=0)

    # -- the analysis -----------------------------------------------------------------------
    @property
    def reducers(self) -> tuple:
        """The analysis functions (analysis/) that reduce it: f(Reduction) -> (variables,
        coordinates, attributes) of the analysis file."""
        return ()


# -- checks shared by the sections ------------------------------------------------------------

def check_times(name: str, times, t_max: float) -> None:
    bad = [t for t in times if not (0 < t <= t_max * (1 + 1e-12))]
    if bad:
        raise ValueError(f"observe.{name}.times must lie in (0, t_max={t_max}] (got {bad[0]})")


def check_interval(name: str, interval: float, dt, t_max: float) -> None:
    if not ((dt == "auto" or dt <= interval) and interval <= t_max):
        raise ValueError(f"observe.{name}.interval must lie in [dt, t_max] = "
                         f"[{dt}, {t_max}] (got {interval})")


def check_realizations(name: str, which, R: int) -> None:
    bad = [r for r in which if not 0 <= r < R]
    if bad:
        raise ValueError(f"observe.{name}.realizations must be indices in 0..{R - 1} "
                         f"(got {bad[0]})")
