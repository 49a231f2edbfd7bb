"""The observables as rows: what a realization records, when, and how it is written.

A row (an ``Observable``) says its name, the ``observe`` section of the spec that asks for it
(None: always recorded), which realizations record it, its schedule (the observation steps, a
field of ensemble.Schedule), its arrays for one realization (``allocate``), what it takes from
the state at one of its steps (``record``), the netCDF variables it declares (dims, units,
long_name) with the coordinates they need, and the analysis functions that reduce it
(``reducers``, names in analysis.py).  The realization driver (ensemble._attempt) is a loop over
the steps that calls the rows; the store writes what the rows declare.  Adding an observable is
one row here (and its tests); docs/DESIGN.md has a worked example.

This module is light (numpy only): the kernels it calls (observers.py) are imported when a row
records, so that the store and the resource estimate read the declarations without numba.
Definitions of every quantity: docs/MODEL.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .schedule import Schedule, gap_contacts, spacetime_beads
from .spec import RunSpec

#: a realization whose relative energy error passes this (or turns non-finite) has blown up:
#: it stops at once; its later samples are NaN and blow_up_time says when
BLOWUP_ENERGY_ERROR = 0.1
BLOWUP_CHECK_STEPS = 1000  # the energy is checked at least this often (steps), besides samples
#: the energy error a blown-up realization's suggested dt aims at (the project's usual target)
SUGGEST_DT_TOLERANCE = 1e-4
#: energy within WALL_SITES beads of either wall above WALL_FRACTION of E: it reached a wall
WALL_SITES = 5
WALL_FRACTION = 1e-8

#: units (UDUNITS): the normalized quantities are dimensionless; the words go to long_name
NORMALIZED_TIME = "1"
NORMALIZED_ENERGY = "1"
NORMALIZED_LENGTH = "1"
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
    """A netCDF variable of the run file: one array per realization, stacked."""

    name: str
    dims: tuple  # the first is the realization dimension
    units: str
    long_name: str
    dtype: type = np.float64


class Observation:
    """The state of one realization at one observation step, with what several rows share
    computed once: the bead energies E_n and their moments."""

    def __init__(self, spec: RunSpec, chain, u, p, H: float, error: float, t: float,
                 E: np.ndarray):
        from .measures import energies

        self.spec, self.chain, self.u, self.p, self.n0 = spec, chain, u, p, spec.site
        self.H, self.error, self.t = H, error, t
        self.E = energies(chain, u, p, E)
        self.tangent = None  # the deviation vector the stepper follows (ensemble.Tangent)
        self._moments = None

    @property
    def moments(self) -> tuple[float, float, float]:
        """(sum_n E_n, m2 about n0, P) over beads 1..N."""
        if self._moments is None:
            from .measures import energy_moments
            self._moments = energy_moments(self.E, self.n0, 1, self.chain.N)
        return self._moments


class Observable:
    """One row.  Subclasses set the class attributes and override what they need."""

    name = ""
    section: Optional[str] = None  # spec.observe.<section> that asks for it; None: always
    schedule: Optional[str] = None  # the Schedule field of its steps; None: records nothing
    reducers: tuple = ()  # analysis.py functions that reduce it

    def active(self, spec: RunSpec) -> bool:
        """Does the spec ask for this row at all?"""
        return self.section is None or getattr(spec.observe, self.section) is not None

    def realizations(self, spec: RunSpec) -> Optional[list]:
        """The realizations that record it: those its section lists (``realizations``), or
        None (every one)."""
        sec = getattr(spec.observe, self.section, None) if self.section else None
        which = getattr(sec, "realizations", None)
        return None if which is None else list(which)

    def wanted(self, spec: RunSpec, realization: int) -> bool:
        which = self.realizations(spec)
        return self.active(spec) and (which is None or realization in which)

    def steps(self, sched: Schedule) -> np.ndarray:
        return getattr(sched, self.schedule) if self.schedule else np.zeros(0, np.int64)

    def variables(self, spec: RunSpec) -> tuple:
        return ()

    def shapes(self, spec: RunSpec, sched: Schedule) -> dict:
        """name -> shape of one realization's array."""
        return {}

    def allocate(self, spec: RunSpec, sched: Schedule, chain) -> dict:
        """One realization's arrays, before the first step."""
        return {v.name: np.zeros(self.shapes(spec, sched)[v.name], v.dtype)
                for v in self.variables(spec)}

    def record(self, obs: Observation, out: dict, j: int) -> None:
        """Record the state at the j-th step of its schedule."""

    def coords(self, spec: RunSpec, sched: Schedule, present) -> dict:
        """Coordinates its variables need: name -> (dim, values, long_name, units)."""
        return {}

    def watch(self, spec: RunSpec) -> Optional[np.ndarray]:
        """Consecutive contacts to check for an opening before every kick (None: none)."""
        return None

    def watched(self, out: dict, first_open: np.ndarray, dt: float) -> None:
        """Record the watch: first_open[j] = steps done before the step in which contact j
        was first seen open, -1 if never (ensemble.Stepper.watch)."""

    def unwatched(self, out: dict, dt: float) -> np.ndarray:
        """first_open back from what ``watched`` recorded (a resumed realization)."""
        return np.zeros(0, np.int64)


class Series(Observable):
    """m2, P, h_n0, H and the energy error at the log-spaced samples (Eqs. 6, 7)."""

    name = "series"
    schedule = "samples"
    reducers = ("reduce_beta", "reduce_participation", "reduce_center_energy",
                "reduce_energy_error")
    NAMES = ("m2", "participation", "center_energy", "energy", "energy_error")

    def variables(self, spec):
        d = ("realization", "time")
        return (
            Variable("m2", d, "1", "second moment of the energy distribution, "
                                   "sum_n (n - n0)^2 h_n, in sites^2"),
            Variable("participation", d, "1",
                     "participation number P = 1 / sum_n h_n^2, in sites"),
            Variable("center_energy", d, "1",
                     "energy fraction h_n0 = E_n0 / E at the excited bead"),
            Variable("energy", d, NORMALIZED_ENERGY,
                     "total energy H (the conserved Hamiltonian)" + IN_ENERGY),
            Variable("energy_error", d, "1", "relative energy error |H(t) - H(0)| / H(0)"),
        )

    def shapes(self, spec, sched):
        return {n: (sched.samples.size,) for n in self.NAMES}

    def allocate(self, spec, sched, chain):
        return {n: np.full(sched.samples.size, np.nan) for n in self.NAMES}

    def record(self, obs, out, j):
        esum, m2, P = obs.moments
        out["m2"][j], out["participation"][j] = m2, P
        out["center_energy"][j] = obs.E[obs.n0] / esum
        out["energy"][j] = obs.H
        out["energy_error"][j] = obs.error


class Radii(Observable):
    """The radii of the realization (its disorder), R_n / R."""

    name = "radii"

    def variables(self, spec):
        return (Variable("radii", ("realization", "bead"), "1",
                         "bead radius R_n / R (R = chain.radius_m)"),)

    def shapes(self, spec, sched):
        return {"radii": (spec.chain.N + 2,)}

    def allocate(self, spec, sched, chain):
        return {"radii": chain.radii}


class Walls(Observable):
    """Has energy reached a wall?  The largest share within WALL_SITES beads of either wall and
    the first sample time it passed WALL_FRACTION."""

    name = "walls"
    schedule = "samples"

    def variables(self, spec):
        return (
            Variable("wall_energy_max", ("realization",), "1",
                     f"largest share of the energy within {WALL_SITES} beads of either wall"),
            Variable("wall_time", ("realization",), NORMALIZED_TIME,
                     f"first sample time with more than {num(WALL_FRACTION)} of the energy within "
                     f"{WALL_SITES} beads of a wall, NaN if never" + IN_TIME),
        )

    def allocate(self, spec, sched, chain):
        return {"wall_energy_max": np.array(0.0), "wall_time": np.array(np.nan)}

    @staticmethod
    def wall_beads(N: int) -> np.ndarray:
        ws = min(WALL_SITES, N)
        return np.unique(np.r_[np.arange(1, ws + 1), np.arange(N - ws + 1, N + 1)])

    def record(self, obs, out, j):
        wall = float(obs.E[self.wall_beads(obs.chain.N)].sum() / obs.moments[0])
        if wall > out["wall_energy_max"]:
            out["wall_energy_max"] = np.array(wall)
        if wall > WALL_FRACTION and np.isnan(out["wall_time"]):
            out["wall_time"] = np.array(obs.t)


class Profiles(Observable):
    """Energy profiles h_n of every bead at the times of observe.profiles."""

    name = "profiles"
    section = "profiles"
    schedule = "profiles"
    reducers = ("reduce_profiles",)

    def variables(self, spec):
        return (Variable("energy_profile", ("realization", "profile_time", "bead"), "1",
                         "energy fraction h_n = E_n / sum E_n"),)

    def shapes(self, spec, sched):
        return {"energy_profile": (sched.profiles.size, spec.chain.N + 2)}

    def record(self, obs, out, j):
        out["energy_profile"][j] = obs.E / obs.E.sum()

    def coords(self, spec, sched, present):
        return {"profile_time": ("profile_time", sched.profiles * sched.dt,
                                 "time of the energy profiles" + IN_TIME, NORMALIZED_TIME)}


class Gaps(Observable):
    """Which contacts near n0 are open: on the linear time grid of observe.gaps from t = 0,
    and whether (and first when) each was ever open, checked before every kick."""

    name = "gaps"
    section = "gaps"
    schedule = "gaps"
    reducers = ("reduce_gaps",)

    def variables(self, spec):
        d = ("realization", "contact")
        return (Variable("gap_open", ("realization", "gap_time", "contact"), "1",
                         "1 where contact n is open: delta_n + u_{n-1} - u_n < 0", np.uint8),
                Variable("gap_ever_open", d, "1",
                         "1 where contact n was open at some kick of the run (checked before "
                         "every kick, at the u it uses)", np.uint8),
                Variable("gap_first_open_time", d, NORMALIZED_TIME,
                         "start of the step in whose kicks contact n was first seen open "
                         "(within one dt), NaN if never" + IN_TIME))

    def shapes(self, spec, sched):
        nc = gap_contacts(spec).size
        return {"gap_open": (sched.gaps.size, nc), "gap_ever_open": (nc,),
                "gap_first_open_time": (nc,)}

    def allocate(self, spec, sched, chain):
        out = super().allocate(spec, sched, chain)
        out["gap_first_open_time"][:] = np.nan
        return out

    def record(self, obs, out, j):
        from .measures import gap_open
        out["gap_open"][j] = gap_open(obs.chain, obs.u, gap_contacts(obs.spec))

    def watch(self, spec):
        return gap_contacts(spec)

    def watched(self, out, first_open, dt):
        seen = first_open >= 0
        out["gap_ever_open"] = seen.astype(np.uint8)
        out["gap_first_open_time"] = np.where(seen, first_open * dt, np.nan)

    def unwatched(self, out, dt):
        t = np.asarray(out["gap_first_open_time"], np.float64)
        return np.where(np.isnan(t), -1, np.rint(np.nan_to_num(t, nan=0.0) / dt)).astype(np.int64)

    def coords(self, spec, sched, present):
        return {"gap_time": ("gap_time", sched.gaps * sched.dt,
                             "time of the gap observations" + IN_TIME, NORMALIZED_TIME),
                "contact": ("contact", gap_contacts(spec),
                            "contact n, between beads n-1 and n", "1")}


class Spacetime(Observable):
    """A space-time map of E_n around n0 for the realizations of observe.spacetime."""

    name = "spacetime"
    section = "spacetime"
    schedule = "spacetime"
    reducers = ("reduce_spacetime",)

    def variables(self, spec):
        return (Variable("spacetime_energy", ("map_realization", "map_time", "map_bead"),
                         NORMALIZED_ENERGY, "bead energy E_n" + IN_ENERGY),)

    def shapes(self, spec, sched):
        return {"spacetime_energy": (sched.spacetime.size, spacetime_beads(spec).size)}

    def record(self, obs, out, j):
        out["spacetime_energy"][j] = obs.E[spacetime_beads(obs.spec)]

    def coords(self, spec, sched, present):
        return {"map_realization": ("map_realization", np.array(present, np.int64),
                                    "realization of the space-time map", "1"),
                "map_time": ("map_time", sched.spacetime * sched.dt,
                             "time of the space-time map" + IN_TIME, NORMALIZED_TIME),
                "map_bead": ("map_bead", spacetime_beads(spec),
                             "bead index n of the space-time map", "1")}


class Velocities(Observable):
    """Velocity snapshots du_n/dt of every bead for the realizations of observe.velocities."""

    name = "velocities"
    section = "velocities"
    schedule = "velocities"
    reducers = ("reduce_velocities",)

    def variables(self, spec):
        return (Variable("velocity", ("velocity_realization", "velocity_time", "bead"),
                         NORMALIZED_VELOCITY, "bead velocity du_n/dt" + IN_VELOCITY),)

    def shapes(self, spec, sched):
        return {"velocity": (sched.velocities.size, spec.chain.N + 2)}

    def record(self, obs, out, j):
        from .measures import velocities
        out["velocity"][j] = velocities(obs.chain, obs.p)

    def coords(self, spec, sched, present):
        return {"velocity_realization": ("velocity_realization", np.array(present, np.int64),
                                         "realization of the velocity snapshots", "1"),
                "velocity_time": ("velocity_time", sched.velocities * sched.dt,
                                  "time of the velocity snapshots" + IN_TIME, NORMALIZED_TIME)}


#: the energy's front drawn over a DVD: the outermost beads with E_n >= this * max_n E_n
#: (E ~ velocity^2: the leading edge of analysis.FRONT_THRESHOLD = 1e-6 on |du/dt|)
ENERGY_FRONT_FRACTION = 1e-12


class Lyapunov(Observable):
    """Tangent dynamics (docs/CHAOS.md): at the log-spaced samples, the finite-time maximum
    Lyapunov exponent of the deviation vector the stepper follows (renormalized at every
    sample), and the second moment, participation number and centroid of its distribution
    xi_n, with the centroid of the energy."""

    name = "lyapunov"
    section = "lyapunov"
    schedule = "samples"
    reducers = ("reduce_lyapunov",)
    NAMES = ("lyapunov", "dvd_m2", "dvd_participation", "dvd_centroid", "energy_centroid")

    def variables(self, spec):
        d = ("realization", "time")
        return (
            Variable("lyapunov", d, "1", "finite-time maximum Lyapunov exponent "
                     "Lambda = ln(||w(t)|| / ||w(0)||) / t, ||w||^2 = sum_n (du_n^2 + dp_n^2), "
                     "in units of the normalized frequency omega_c (1/s: times 1/time_unit_s)"),
            Variable("dvd_m2", d, "1", "second moment of the deviation vector distribution, "
                     "sum_n (n - n0)^2 xi_n, in sites^2"),
            Variable("dvd_participation", d, "1", "participation number of the deviation "
                     "vector distribution, 1 / sum_n xi_n^2, in sites"),
            Variable("dvd_centroid", d, "1", "centre of the deviation vector distribution, "
                     "sum_n (n - n0) xi_n, in sites"),
            Variable("energy_centroid", d, "1",
                     "centre of the energy distribution, sum_n (n - n0) h_n, in sites"),
        )

    def shapes(self, spec, sched):
        return {n: (sched.samples.size,) for n in self.NAMES}

    def allocate(self, spec, sched, chain):
        return {n: np.full(sched.samples.size, np.nan) for n in self.NAMES}

    def record(self, obs, out, j):
        from .measures import centroid, deviation_weights, energy_moments

        w = obs.tangent
        ln = w.renormalize()
        out["lyapunov"][j] = ln / obs.t if obs.t > 0 else np.nan
        xi = deviation_weights(w.du, w.dp)
        N = obs.chain.N
        _, out["dvd_m2"][j], out["dvd_participation"][j] = energy_moments(xi, obs.n0, 1, N)
        out["dvd_centroid"][j] = centroid(xi, obs.n0, 1, N)
        out["energy_centroid"][j] = centroid(obs.E, obs.n0, 1, N)


class DeviationDistribution(Observable):
    """The deviation vector distribution xi_n of every bead at the times of observe.dvd, with
    the leading edges of the energy distribution at the same times."""

    name = "dvd"
    section = "dvd"
    schedule = "dvd"
    reducers = ("reduce_dvd",)

    def variables(self, spec):
        return (Variable("dvd", ("realization", "dvd_time", "bead"), "1",
                         "deviation vector distribution xi_n = (du_n^2 + dp_n^2) / ||w||^2"),
                Variable("dvd_energy_front", ("realization", "dvd_time", "side"), "1",
                         "n - n0 of the outermost beads left and right with E_n >= "
                         f"{num(ENERGY_FRONT_FRACTION)} max_n E_n (the energy's leading "
                         "edges), in sites", np.int64))

    def shapes(self, spec, sched):
        return {"dvd": (sched.dvd.size, spec.chain.N + 2),
                "dvd_energy_front": (sched.dvd.size, 2)}

    def record(self, obs, out, j):
        from .measures import deviation_weights, front_edges

        xi = deviation_weights(obs.tangent.du, obs.tangent.dp)
        out["dvd"][j] = xi / xi.sum()
        out["dvd_energy_front"][j] = front_edges(obs.E, obs.n0, ENERGY_FRONT_FRACTION)

    def coords(self, spec, sched, present):
        return {"dvd_time": ("dvd_time", sched.dvd * sched.dt,
                             "time of the deviation vector distributions" + IN_TIME,
                             NORMALIZED_TIME),
                "side": ("side", np.array([-1, 1], np.int64), "-1: left of n0, 1: right", "1")}


#: the rows, in the order their variables appear in the run file
ROWS = (Series(), Radii(), Walls(), Profiles(), Gaps(), Spacetime(), Velocities(), Lyapunov(),
        DeviationDistribution())

#: what the driver and the store add per realization (not observed: the run's own record)
STATUS_VARIABLES = (
    Variable("blow_up_time", ("realization",), NORMALIZED_TIME,
             f"time the realization blew up (energy error > {num(BLOWUP_ENERGY_ERROR)} or "
             f"non-finite; its later samples are NaN), NaN if it did not" + IN_TIME),
    Variable("energy_error_max", ("realization",), "1", "largest energy_error of the realization"),
    Variable("dt_used", ("realization",), NORMALIZED_TIME,
             "time step of the realization: integration.dt, or dt / 2^k after k retries"
             + IN_TIME),
    Variable("energy_tolerance_exceeded", ("realization",), "1",
             "1 where energy_error_max > integration.energy_tolerance", np.uint8),
)


def all_variables(spec: Optional[RunSpec] = None) -> dict:
    """name -> Variable of every variable a run file can hold (of ``spec``: those it asks)."""
    from .spec import spec_from_dict

    if spec is None:  # every section on, to list them all
        spec = spec_from_dict({"chain": {"N": 3},
                               "integration": {"t_max": 1.0, "method": "ABA864"},
                               "observe": {"profiles": {"times": [1.0]}, "gaps": {"interval": 1.0},
                                           "spacetime": {"interval": 1.0},
                                           "velocities": {"times": [1.0]},
                                           "lyapunov": {}, "dvd": {"times": [1.0]}}})
    out = {}
    for row in ROWS:
        if row.active(spec):
            out.update({v.name: v for v in row.variables(spec)})
    out.update({v.name: v for v in STATUS_VARIABLES})
    return out
