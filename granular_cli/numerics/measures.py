"""Observables: small functions over the state (u, p) of one chain (docs/MODEL.md §3, §6).

    h_n = E_n / sum_n E_n,   m2 = sum_n (n - n0)^2 h_n,   P = 1 / sum_n h_n^2
The conserved total energy ("energy") is the Hamiltonian H = sum_n p_n^2/(2 m_n) + sum_c V_c
over all N+1 contacts; it equals sum_n E_n of Eq. 3 up to half the two wall contacts' energy,
which is zero while no energy reaches the walls.  All energies are normalized (see chain.Units).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..physics.chain import Chain
from .forces import bead_energies, contact_energy


@njit(cache=True)
def energy_moments(E, n0, lo, hi):
    """(sum E_n, m2, P) over beads lo..hi of the bead energies E (Eqs. 6, 7)."""
    s = 0.0
    s2 = 0.0
    sx = 0.0
    for n in range(lo, hi + 1):
        e = E[n]
        d = n - n0
        s += e
        s2 += e * e
        sx += d * d * e
    return s, sx / s, s * s / s2


@njit(cache=True)
def hamiltonian(chain, u, p, lo, hi):
    """H = sum_{n=lo..hi} p_n^2/(2 m_n) + sum_{c=lo..hi+1} V_c: the conserved energy.
    ``chain``: chain.ChainArrays, or the plain tuple of its fields (faster to call from Python,
    see integrators.integrate_plain)."""
    model, invm, A, delta, invdelta, K, K3, K4 = chain
    h = 0.0
    for n in range(lo, hi + 1):
        h += 0.5 * p[n] * p[n] * invm[n]
    for c in range(lo, hi + 2):
        h += contact_energy(model, u[c - 1] - u[c], A[c], delta[c], invdelta[c], K[c], K3[c],
                            K4[c])
    return h


def energies(chain: Chain, u: np.ndarray, p: np.ndarray, out: np.ndarray | None = None):
    """Bead energies E_n, n = 0..N+1 (zero at the walls), in normalized energy units."""
    if out is None:
        out = np.zeros(u.size)
    bead_energies(tuple(chain.kernel), u, p, out, 1, chain.N)  # plain: a faster call
    return out


def total_energy(chain: Chain, u: np.ndarray, p: np.ndarray) -> float:
    return hamiltonian(tuple(chain.kernel), u, p, 1, chain.N)  # plain: a faster call


def gap_open(chain: Chain, u: np.ndarray, contacts: np.ndarray) -> np.ndarray:
    """1 where contact c is open, delta'_c + u_{c-1} - u_c < 0, else 0 (uint8)."""
    x = u[contacts - 1] - u[contacts]
    return (chain.delta[contacts] + x < 0.0).astype(np.uint8)


def velocities(chain: Chain, p: np.ndarray) -> np.ndarray:
    """du_n/dt of beads 0..N+1 (walls 0)."""
    return p * chain.invm


@njit(cache=True)
def centroid(E, n0, lo, hi):
    """sum_n (n - n0) E_n / sum_n E_n over beads lo..hi: the centre of a distribution, in
    sites from n0."""
    s = 0.0
    sx = 0.0
    for n in range(lo, hi + 1):
        s += E[n]
        sx += (n - n0) * E[n]
    return sx / s


def deviation_weights(du: np.ndarray, dp: np.ndarray) -> np.ndarray:
    """du_n^2 + dp_n^2 of beads 0..N+1: the deviation vector distribution before its norm,
    xi_n = (du_n^2 + dp_n^2) / ||w||^2 (Skokos, Gkolias & Flach 2013)."""
    return du * du + dp * dp


def front_edges(E: np.ndarray, n0: int, fraction: float) -> tuple[int, int]:
    """(n_left - n0, n_right - n0): the outermost beads on either side of n0 (n0 included)
    with E_n >= fraction * max_n E_n, the leading edges of the distribution E."""
    big = np.flatnonzero(E >= fraction * E.max())
    return int(big[0]) - n0, int(big[-1]) - n0
