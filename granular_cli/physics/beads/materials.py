"""Beads of several materials and sizes (docs/MODEL.md §8): each bead's radius, density,
Young's modulus and Poisson ratio give its normalized mass and each contact's Hertz factor.

Two beads touch by Hertz's law for two materials: 1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2,
1/R* = 1/R_1 + 1/R_2, A = (4/3) E* sqrt(R*).  The normalized units refer to two beads of the
chain's own material (chain.youngs_modulus_Pa, poisson_ratio, density_kg_m3) and of radius R~
(ChainSpec.reference_radius): E~* = E / (2 (1 - nu^2)), R~* = R~ / 2, so that
    a_n = A_n / A~ = (E*_n / E~*) sqrt(R*_n / (R~ / 2)),    m'_n = (rho_n / rho) (R_n / R~)^3.
One material throughout gives today's a_n = sqrt(2 r_{n-1} r_n / (r_{n-1} + r_n)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Beads


@dataclass(frozen=True)
class Table:
    """Beads 0..N+1 (0 and N+1 the walls' spheres) as materials: radius R_n / R (R =
    chain.radius_m), density [kg/m^3], Young's modulus [Pa], Poisson ratio."""

    radius: np.ndarray
    density: np.ndarray
    modulus: np.ndarray
    poisson: np.ndarray

    def replaced(self, sites, kinds) -> "Table":
        """This table with bead ``sites[j]`` of kind ``kinds[j]`` (radius, density, modulus,
        poisson) each: the defects."""
        cols = [c.copy() for c in (self.radius, self.density, self.modulus, self.poisson)]
        for n, kind in zip(sites, kinds):
            for col, v in zip(cols, kind):
                col[n] = v
        return Table(*cols)


def kind_values(kind, chain) -> tuple[float, float, float, float]:
    """(radius / R, density, modulus, poisson) of a spec's bead kind (absent keys: the
    chain's own material)."""
    return (kind.radius,
            chain.density_kg_m3 if kind.density_kg_m3 is None else kind.density_kg_m3,
            chain.youngs_modulus_Pa if kind.youngs_modulus_Pa is None else kind.youngs_modulus_Pa,
            chain.poisson_ratio if kind.poisson_ratio is None else kind.poisson_ratio)


def uniform(N: int, chain, radius: float = 1.0) -> Table:
    """N + 2 beads of the chain's own material and one radius (units of R)."""
    full = np.full(N + 2, 1.0)
    return Table(radius * full, chain.density_kg_m3 * full, chain.youngs_modulus_Pa * full,
                 chain.poisson_ratio * full)


def beads_of(table: Table, chain) -> Beads:
    """The Beads of a table: m'_n and a_n against two beads of the chain's own material and
    radius R~ (module docstring)."""
    r = table.radius / chain.reference_radius  # R_n / R~
    invm = 1.0 / ((table.density / chain.density_kg_m3) * r ** 3)
    compliance = (1.0 - table.poisson ** 2) / table.modulus  # (1 - nu^2) / E of each bead
    e_star = 1.0 / (compliance[:-1] + compliance[1:])  # E* of contacts 1..N+1
    e_ref = chain.youngs_modulus_Pa / (2.0 * (1.0 - chain.poisson_ratio ** 2))
    r_star = r[:-1] * r[1:] / (r[:-1] + r[1:])  # R* / R~
    a = np.zeros(r.size)
    a[1:] = (e_star / e_ref) * np.sqrt(2.0 * r_star)
    return Beads(np.asarray(table.radius, dtype=np.float64), invm, a)
