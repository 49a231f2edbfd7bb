"""A driven wall (``excitation.kind: drive``) and dissipation (``dissipation``), docs/MODEL.md
§9: at every sample the wall's work on the chain so far, W_in, where the wall is, and the force
on each wall, what an experiment's force sensors measure (the right wall's, against the drive's
frequency, is the chain's transmission); the energy the dashpots took, W_diss.  The energy
balance H - H(0) = W_in - W_diss holds but for the splitting's error."""

from __future__ import annotations

import numpy as np

from ..physics.boundaries import boundary_of
from .base import IN_TIME, NORMALIZED_TIME, Observable, Variable

#: the wall forces' unit: F, the static force (the normalized force unit m~ omega~_c^2 delta~
#: is 6 F, docs/MODEL.md §2, so a force of c normalized is 6 c in units of F)
FORCE = "1"


def has_balance(spec) -> bool:
    """Whether H changes by design (a driven wall feeds it, dashpots drain it): the energy
    error is then the balance's, |H - H(0) - W_in + W_diss| over its scale (docs/MODEL.md §9)."""
    return boundary_of(spec).moves or spec.dissipation is not None


def balance_terms(driven: bool, damped: bool) -> str:
    """The energy balance of a scene whose H changes by design: W_in of a driven wall, W_diss
    of dashpots, as the scene has them."""
    return ("|H(t) - H(0)" + (" - W_in" if driven else "") + (" + W_diss" if damped else "")
            + "|")


def balance_names(driven: bool, damped: bool) -> tuple[str, str]:
    """The long names of ``energy`` and ``energy_error`` where H changes by design: the terms
    of the balance the scene has and the error's scale (the realization's check_energy)."""
    how = " and ".join(w for w, on in (("fed by the driven wall", driven),
                                       ("drained by the dashpots", damped)) if on)
    scale = ["|H(0)|", "|H|"] + ["W_in"] * driven + ["W_diss"] * damped + \
        ["K'_1 a^2 / 2"] * driven
    return (f"total energy H of the chain ({how})",
            f"relative error of the energy balance {balance_terms(driven, damped)} over the "
            f"largest of {', '.join(scale[:-1])} and {scale[-1]}")


def contact_force(chain, u: np.ndarray, n: int) -> float:
    """The force of contact n (between beads n-1 and n) less its static part, in units of F
    (the kernels' c times 6: they carry the static force as 1/6)."""
    from ..numerics.forces import _contact_forces

    c = np.zeros(2)
    sl = slice(n - 1, n + 1)
    _contact_forces(chain.model, u[sl], chain.A[sl], chain.invdelta[sl], chain.K[sl],
                    chain.K3[sl], chain.K4[sl], c)
    return 6.0 * float(c[1])


class DrivenWall(Observable):
    """W_in, u_0 and the two wall forces at the samples of a driven run."""

    name = "drive"
    schedule = "samples"

    def active(self, spec) -> bool:
        return boundary_of(spec).moves

    def variables(self, spec):
        d = ("realization", "time")
        return (Variable("work_in", d, "1", "the driven wall's work on the chain since t = 0, "
                         "W_in (normalized energy): H - H(0) = W_in but for the splitting's "
                         "error"),
                Variable("wall_position", d, "1", "the driven (left) wall's displacement u_0, "
                         "normalized (delta~)"),
                Variable("wall_force_left", d, FORCE, "elastic force of contact 1 on the driven "
                         "wall, less the static F, in units of F (compression positive; with "
                         "dashpots their force comes on top)"),
                Variable("wall_force_right", d, FORCE, "force of contact N+1 on the fixed right "
                         "wall, less the static F, in units of F (compression positive): what "
                         "a force sensor there measures"))

    def shapes(self, spec, sched):
        return {v.name: (sched.samples.size,) for v in self.variables(spec)}

    def record(self, obs, out, j):
        out["work_in"][j] = obs.work
        out["wall_position"][j] = obs.u[0]
        out["wall_force_left"][j] = contact_force(obs.chain, obs.u, 1)
        out["wall_force_right"][j] = contact_force(obs.chain, obs.u, obs.chain.N + 1)


class Dissipated(Observable):
    """With dissipation (dashpots across the closed contacts): the energy they took since
    t = 0, W_diss, at every sample (the balance H - H(0) = W_in - W_diss)."""

    name = "dissipated"
    schedule = "samples"

    def active(self, spec) -> bool:
        return spec.dissipation is not None

    def variables(self, spec):
        return (Variable("dissipated", ("realization", "time"), "1",
                         "energy the dashpots took since t = 0, W_diss (normalized energy): "
                         "H - H(0) = W_in - W_diss but for the splitting's error"),)

    def shapes(self, spec, sched):
        return {"dissipated": (sched.samples.size,)}

    def record(self, obs, out, j):
        out["dissipated"][j] = obs.dissipated

    @property
    def reducers(self):
        from ..analysis.scene import reduce_dissipated
        return (reduce_dissipated,)


#: the late wall forces are sampled this many times per drive period ...
SAMPLES_PER_PERIOD = 16
#: ... at most this many times (the stride grows for long runs)
MAX_FORCE_SAMPLES = 4096


class WallForces(Observable):
    """With a drive: both wall forces over the run's second half at SAMPLES_PER_PERIOD steps
    per drive period (at most MAX_FORCE_SAMPLES), for the transmission (the right wall's RMS
    force against the drive's frequency); the ramp should end before t_max / 2."""

    name = "wall_forces"
    schedule = "wall_forces"

    def active(self, spec) -> bool:
        return boundary_of(spec).moves

    def schedule_steps(self, spec, dt, n_steps):
        period = 2.0 * np.pi / spec.excitation.frequency
        stride = max(1, int(round(period / (SAMPLES_PER_PERIOD * dt))))
        start = n_steps // 2
        stride = max(stride, -(-(n_steps - start) // MAX_FORCE_SAMPLES))
        return np.arange(n_steps, start - 1, -stride)[::-1]

    def variables(self, spec):
        d = ("realization", "force_time")
        return (Variable("late_force_left", d, FORCE, "force of contact 1 on the driven wall, "
                         "less F, in units of F, over the run's second half"),
                Variable("late_force_right", d, FORCE, "force of contact N+1 on the fixed right "
                         "wall, less F, in units of F, over the run's second half"))

    def shapes(self, spec, sched):
        return {v.name: (sched.wall_forces.size,) for v in self.variables(spec)}

    def record(self, obs, out, j):
        out["late_force_left"][j] = contact_force(obs.chain, obs.u, 1)
        out["late_force_right"][j] = contact_force(obs.chain, obs.u, obs.chain.N + 1)

    def coords(self, spec, sched, present):
        return {"force_time": ("force_time", sched.wall_forces * sched.dt,
                               "time of the late wall forces" + IN_TIME, NORMALIZED_TIME)}

    @property
    def reducers(self):
        from ..analysis.scene import reduce_transmission
        return (reduce_transmission,)
