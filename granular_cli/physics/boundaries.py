"""What holds the chain at its ends: beads 0 and N+1 (docs/MODEL.md §1, §9).

Two boundaries, both walls of infinite mass (1/m' = 0, so that no kick or drift ever moves
them by a force) whose contacts with beads 1 and N are Hertz contacts of two radii drawn with
the chain:

- ``fixed`` (every scene but a drive): u_0 = u_{N+1} = 0 and p_0 = p_{N+1} = 0 at every t;
- ``driven`` (``excitation: {kind: drive}``): the right wall fixed, the left one moved by a
  prescribed u_0(t) = a r(t) sin(w t) (``wall_motion``), r a smooth ramp from 0 to 1 over
  [0, T]; the stage loop puts it where it is at each kick's time and adds its work
  (integrators._run).

A boundary holds the chain's ends by what it does to the arrays of beads 0 and N+1 and of
contacts 1 and N+1 (``hold``) and sets the stepper going (``apply``: nothing, or the wall's
motion); docs/DESIGN.md shows a third one (pistons: free ends pushed by the static force).
``wall_motion`` is a plain function the kernels compile in (integrators.py), as the laws' are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FixedWalls:
    """Two walls that never move: beads 0 and N+1 at u = 0, of infinite mass."""

    name: str = "fixed"
    moves = False  # no work is done on the chain

    def hold(self, invm: np.ndarray, A: np.ndarray, delta: np.ndarray, invdelta: np.ndarray,
             K: np.ndarray) -> None:
        """Hold the ends, in place: the walls' 1/m' set to 0; the wall contacts as drawn."""
        invm[0] = invm[-1] = 0.0

    def apply(self, stepper) -> None:
        """Nothing to set: the stage loop holds u_0 = u_{N+1} = 0 (1/m' = 0)."""

    def energy_scale(self, K1: float) -> float:
        """The balance error's floor of scale where the chain starts at rest: none."""
        return 0.0


def wall_motion(drive, t):
    """(u_0, du_0/dt) of the driven wall at time t, drive = [a, w, T]: u_0 = a r(t) sin(w t),
    r = sin^2(pi t / (2T)) on [0, T] (smooth: r' = 0 at both ends), 1 after it (T = 0: 1 from
    the start).  A plain function: integrators.py compiles it into the stage loop."""
    a, w, T = drive[0], drive[1], drive[2]
    if T > 0.0 and t < T:
        x = 0.5 * math.pi * t / T
        r = math.sin(x) ** 2
        dr = 0.5 * math.pi / T * math.sin(2.0 * x)
    else:
        r, dr = 1.0, 0.0
    sw, cw = math.sin(w * t), math.cos(w * t)
    return a * r * sw, a * (dr * sw + r * w * cw)


@dataclass(frozen=True)
class DrivenWall(FixedWalls):
    """The left wall moved as u_0(t) = a r(t) sin(w t) (``wall_motion``; a = amplitude,
    normalized by delta~, w = frequency by omega_c, T = ramp by 1/omega_c), the right wall
    fixed.  Both of infinite mass: the chain does not move the left wall, the drive does."""

    name: str = "driven"
    amplitude: float = 0.0
    frequency: float = 0.0
    ramp: float = 0.0
    moves = True  # the wall's work W_in enters the energy balance

    @property
    def drive(self) -> np.ndarray:
        """[a, w, T], as the stage loop takes it (integrators.Scene)."""
        return np.array([self.amplitude, self.frequency, self.ramp], dtype=np.float64)

    def apply(self, stepper) -> None:
        """Move the left wall from t = 0 (Stepper.drive: the window opened to what the push
        reaches, the wall's work in stepper.work[0])."""
        stepper.drive(self.amplitude, self.frequency, self.ramp)

    def energy_scale(self, K1: float) -> float:
        """The balance error's floor of scale (the chain starts at rest: H(0) = 0 and H, W_in
        grow from 0): contact 1 (of stiffness K1) compressed by the wall's amplitude."""
        return 0.5 * K1 * self.amplitude ** 2


#: the boundaries by name; the chain's ends are ``fixed`` unless a scene asks otherwise
BOUNDARIES = {"fixed": FixedWalls(), "driven": DrivenWall()}
FIXED = BOUNDARIES["fixed"]


def boundary_of(spec) -> FixedWalls:
    """The boundary a spec's scene has: a driven wall for ``excitation: {kind: drive}`` (its
    amplitude, frequency and ramp), else the two fixed walls."""
    ex = spec.excitation
    if ex.kind == "drive":
        return DrivenWall(amplitude=float(ex.amplitude), frequency=float(ex.frequency),
                          ramp=float(ex.ramp or 0.0))
    return FIXED
