"""The chain the kernels take: one realization in normalized units, as flat float64 arrays
(docs/MODEL.md §1-§2), its units and its hash.

Beads n = 0 .. N+1 (0 and N+1 are the walls, with radii of their own); contact n joins beads
n-1 and n, n = 1 .. N+1.  Per-contact arrays have length N+2 with index 0 unused, so that
contact n is at index n.

Normalized units (Eq. 2): every tilde quantity is that of two beads of the mean radius
R~ = (alpha+1) R / 2.  With a_n = A_n / A~:
    A'_n = a_n / 6,  delta'_n = a_n^(-2/3),  m'_n = (R_n/R~)^3,  K'_n = a_n^(2/3) / 4,
and every contact carries the static force A'_n delta'_n^(3/2) = 1/6.

The FPUT laws (docs/MODEL.md §7) have the Hertz chain's arrays, and the coefficients K3, K4 of
the expanded force (fput_coefficients, from K and invdelta).
"""

from __future__ import annotations

import hashlib
import itertools
import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Optional

import numpy as np


@dataclass(frozen=True)
class Units:
    """Conversions from normalized to SI units for one chain spec (docs/MODEL.md §2)."""

    mean_radius_m: float  # R~
    A_tilde: float  # A~ [N / m^(3/2)]
    delta_tilde_m: float  # delta~ [m], the length unit
    mass_kg: float  # m~ [kg], the mass unit
    omega_c: float  # omega~_c [1/s]

    @property
    def time_s(self) -> float:
        """One normalized time unit in seconds, 1/omega~_c."""
        return 1.0 / self.omega_c

    @property
    def length_m(self) -> float:
        return self.delta_tilde_m

    @property
    def energy_J(self) -> float:
        """One normalized energy unit in joules, m~ omega~_c^2 delta~^2 (= 6 F delta~)."""
        return self.mass_kg * self.omega_c**2 * self.delta_tilde_m**2

    def as_attrs(self) -> dict:
        return {
            "time_unit_s": self.time_s,
            "length_unit_m": self.length_m,
            "energy_unit_J": self.energy_J,
            "mass_unit_kg": self.mass_kg,
            "mean_radius_m": self.mean_radius_m,
        }


def units(chain) -> Units:
    """Normalization of docs/MODEL.md §2 for ``chain`` (a spec.ChainSpec).  F = 0 runs keep the units computed with force_N."""
    E, nu, rho, F = chain.youngs_modulus_Pa, chain.poisson_ratio, chain.density_kg_m3, chain.force_N
    Rt = chain.reference_radius * chain.radius_m  # R~ (the mean radius of today's chain)
    A_t = (2.0 / 3.0) * E * math.sqrt(Rt / 2.0) / (1.0 - nu**2)
    d_t = (F / A_t) ** (2.0 / 3.0)
    m_t = (4.0 / 3.0) * math.pi * rho * Rt**3
    w_c = math.sqrt(6.0 * A_t * math.sqrt(d_t) / m_t)
    return Units(Rt, A_t, d_t, m_t, w_c)


class ChainArrays(NamedTuple):
    """The chain as the numba kernels take it (forces.py, integrators.py, measures.py): the
    model code and the arrays of ``Chain``, in one argument."""

    model: int  # a law's model code (physics/laws/)
    invm: np.ndarray  # 1/m'_n of beads 0..N+1 (0 at fixed walls)
    A: np.ndarray  # A'_n of contacts 1..N+1 (index 0 unused)
    delta: np.ndarray  # delta'_n (0 when F = 0)
    invdelta: np.ndarray  # 1/delta'_n
    K: np.ndarray  # K'_n (= K2 of the FPUT laws)
    K3: np.ndarray  # K3_n = K'_n / (4 delta'_n), the FPUT laws' x^2 coefficient (0 when F = 0)
    K4: np.ndarray  # K4_n = -K'_n / (24 delta'_n^2), fput4's x^3 coefficient (0 when F = 0)


@dataclass
class Chain:
    """One realization in normalized units, as flat float64 arrays for the kernels.

    Bead arrays (length N+2): ``invm`` = 1/m'_n (0 at fixed walls).  Contact arrays (length
    N+2, index 0 unused): ``A`` = A'_n, ``delta`` = delta'_n (0 when F = 0), ``invdelta`` =
    1/delta'_n, ``K`` = K'_n, and the FPUT coefficients ``K3``, ``K4`` (fput_coefficients:
    computed from K and invdelta when not given).  ``model`` is a law's model code.
    """

    model: int
    radii: np.ndarray
    invm: np.ndarray
    A: np.ndarray
    delta: np.ndarray
    invdelta: np.ndarray
    K: np.ndarray
    K3: np.ndarray = None
    K4: np.ndarray = None
    #: excitation.overlap (initial.make_chain): the bead of the drawn chain turned to n0 and
    #: the share of its linear energy in the band of modes; None for an untouched draw
    turned: Optional[tuple[int, float]] = None

    def __post_init__(self):
        if self.K3 is None or self.K4 is None:
            self.K3, self.K4 = fput_coefficients(self.K, self.invdelta)

    @property
    def N(self) -> int:
        return self.radii.size - 2

    @cached_property
    def kernel(self) -> ChainArrays:
        """The arrays as the kernels take them (built once; the arrays are shared, not copied)."""
        return ChainArrays(int(self.model), self.invm, self.A, self.delta, self.invdelta, self.K,
                           self.K3, self.K4)

    @property
    def masses(self) -> np.ndarray:
        """m'_n of beads 1..N, in units of m~ (docs/MODEL.md §2)."""
        return 1.0 / self.invm[1:-1]

    @cached_property
    def hash(self) -> int:
        """The chain's identity, whatever the law that runs it: the first 8 bytes of the
        sha256 of its beads' radii, 1/m' and Hertz constants A' (float64, in that order), as a
        signed 64-bit integer.  Two runs of equal hashes ran the same beads (a Hertz chain
        and its harmonic or FPUT expansion, with or without precompression, share it; the
        bead order counts: excitation.overlap's turn changes it)."""
        return chain_hash(self.radii, self.invm, self.A)


def chain_hash(radii: np.ndarray, invm: np.ndarray, A: np.ndarray) -> int:
    """Chain.hash of these arrays (as a run file records it: ``chain_hash``)."""
    h = hashlib.sha256()
    for a in (radii, invm, A):
        h.update(np.ascontiguousarray(a, dtype="<f8").tobytes())
    return int.from_bytes(h.digest()[:8], "little", signed=True)


def powers(x: np.ndarray, exponent: float) -> np.ndarray:
    """x ** exponent element by element with the C library's pow (math.pow), never numpy's
    vectorized power: numpy dispatches that by the CPU (on AVX-512 machines to SVML, whose
    last bits differ), the C library's scalar pow is the same on every x86-64 machine with FMA
    (glibc picks another implementation without FMA: docs/USER_GUIDE.md, "Long runs").  On
    machines without AVX-512 numpy's power calls the same pow: these are its numbers there."""
    x = np.asarray(x, dtype=np.float64)
    return np.fromiter(map(math.pow, x.ravel(), itertools.repeat(float(exponent))),
                       np.float64, x.size).reshape(x.shape)


def fput_coefficients(K: np.ndarray, invdelta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K3, K4) of the FPUT laws from the Hertz chain's K' and 1/delta' (docs/MODEL.md §7):
    A'(delta' + x)^(3/2) = A' delta'^(3/2) + K2 x + K3 x^2 + K4 x^3 + O(x^4) with K2 = K',
    K3 = K2 / (4 delta'), K4 = -K2 / (24 delta'^2).  Plain products of the two arrays, so that
    they follow however K and invdelta are computed; 0 where invdelta is (F = 0)."""
    K3 = K * invdelta / 4.0
    K4 = -(K * invdelta * invdelta) / 24.0
    return K3, K4
