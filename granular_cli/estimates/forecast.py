"""What a spec will do, said before it runs: the long-wave sound speed of its chain, how fast
the energy front moves, and whether it reaches a wall by t_max (``run`` and ``status`` warn up
front and name the chain.N that would do).  Pure: numpy only, no kernels."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..physics.boundaries import boundary_of
from ..interface.spec import RunSpec

#: the window front moves at about 1.4 times the long-wave sound speed (measured at the paper's
#: point: 6607 beads per step on average over t <= 1e4, alpha = 2, sound speed 0.47 site per
#: unit time)
WINDOW_SPEED_FACTOR = 1.4


def sound_speed(spec: RunSpec) -> Optional[float]:
    """Long-wave sound speed (sites per unit normalized time) of realization 0, from the
    linearized chain: sqrt(k_eff / <m>), 1/k_eff = <1/K_n>; None for F = 0 (no linear sound)."""
    from ..physics.build import build_chain, draw_radii, model_code  # no numba: status stays quick

    if not spec.linear_spectrum:
        return None
    ch = spec.chain  # an intensive property: 10^5 beads tell it (realization 0's radii)
    if ch.beads is None:
        c = build_chain(draw_radii(min(ch.N, 100000), ch.alpha, spec.ensemble.seed, 0),
                        ch.alpha, model_code(spec.model, ch.precompression))
    else:  # another kind of chain (physics/beads/): realization 0's, whole
        from ..physics.assemble import assemble
        from ..physics.beads import draw

        c = assemble(draw(ch, spec.ensemble.seed, 0), spec.law.form_for(ch.precompression))
    k = c.K[2:-1] if c.N > 1 else c.K[1:]
    m = c.masses
    return float(math.sqrt(1.0 / np.mean(1.0 / k) / np.mean(m)))


#: the forecast keeps the walls this much farther than front speed x t_max
WALL_MARGIN = 0.1


def round_up(x: float) -> int:
    """The smallest round number >= x: two significant digits (4345 -> 4400, 95 -> 95)."""
    if x <= 10:
        return max(1, math.ceil(x))
    step = 10 ** (math.floor(math.log10(x)) - 1)
    return int(math.ceil(x / step - 1e-9) * step)


@dataclass(frozen=True)
class WallForecast:
    """Where the energy front will be at t_max, before any run: it moves at about
    WINDOW_SPEED_FACTOR x the long-wave sound speed (forecast.sound_speed)."""
    speed: float  # sites per unit normalized time
    site: int  # the excited bead n0
    distance: int  # sites from n0 to the nearer wall (walls at 0 and N + 1)
    reach: float  # front speed x t_max x (1 + WALL_MARGIN), sites
    t_wall: float  # distance / speed
    t_max: float
    suggested_N: Optional[int]  # the smallest round N with both walls beyond ``reach``;
    #                             None if the given excitation.site is itself too close to 0
    expected: bool = False  # output.walls: expected (a finite chain meant to reach its walls)

    @property
    def reaches(self) -> bool:
        return self.distance <= self.reach

    @property
    def warns(self) -> bool:
        """Reaching a wall is a mistake (warned by run and status) unless it is expected."""
        return self.reaches and not self.expected

    def line(self) -> str:
        if self.distance == 0:  # an extended initial state (a normal mode)
            return ("walls: the initial state (a normal mode) covers the whole chain, walls "
                    "included, from t = 0; set output.walls: expected if that is meant (it "
                    "silences this warning and the run's wall warning)")
        fix = (f"chain.N: {self.suggested_N} would keep both walls beyond front speed x t_max "
               f"+ {WALL_MARGIN:.0%}" if self.suggested_N is not None else
               f"excitation.site must be above {math.ceil(self.reach)} (or leave it out: the "
               f"middle bead)")
        return (f"walls: the energy front (about {self.speed:.2g} sites per unit time, "
                f"{WINDOW_SPEED_FACTOR:g}x the long-wave sound speed) reaches the nearer wall, "
                f"{self.distance} sites from n0 = {self.site}, at about t = {self.t_wall:.2g}, "
                f"before t_max = {self.t_max:g} or within {WALL_MARGIN:.0%} of it: the samples "
                f"after that see the walls (wall_time in the output); {fix}")


def wall_forecast(spec: RunSpec) -> Optional[WallForecast]:
    """The forecast of ``spec``; None where there is no long-wave sound (F = 0: Hertz
    without precompression).  There the spreading is nonlinear and its speed depends on the
    amplitude (no bound from the spec alone), so nothing is forecast; the run's wall_time
    says afterwards whether energy reached a wall."""
    if no_forecast_reason(spec):  # a driven wall, or no linear sound
        return None
    c = sound_speed(spec)
    if c is None or c <= 0:
        return None
    v = WINDOW_SPEED_FACTOR * c
    N, n0, t_max = spec.chain.N, spec.site, spec.integration.t_max
    reach = v * t_max * (1 + WALL_MARGIN)
    distance = min(n0, N + 1 - n0) if spec.excitation.kind != "mode" else 0
    if spec.excitation.site is None:  # n0 = N // 2: both walls beyond reach for N >= 2 reach
        suggested = round_up(2 * math.floor(reach) + 2)
    elif n0 > reach:  # the right wall N + 1 - n0 > reach
        suggested = round_up(n0 + math.floor(reach))
    else:
        suggested = None
    return WallForecast(v, n0, distance, reach, distance / v, t_max, suggested,
                        spec.output.walls == "expected")


def no_forecast_reason(spec: RunSpec) -> str:
    """Why there is no wall forecast of ``spec``, in words ('' where there is one): the source
    is a wall (energy is meant to be there), or there is no linear sound (F = 0)."""
    if boundary_of(spec).moves:
        return "a driven wall: the energy enters at a wall"
    if not spec.linear_spectrum:
        return "F = 0, no long-wave sound speed to bound the front"
    return ""


def wall_warnings(spec: RunSpec) -> list[str]:
    """[the forecast's line] if the energy front is forecast to reach a wall by t_max, unless
    the spec expects it (output.walls: expected)."""
    f = wall_forecast(spec)
    return [f.line()] if f is not None and f.warns else []
