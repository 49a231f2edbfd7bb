"""Linear stability of the splitting methods, and the time-step limit of a chain.

For the harmonic oscillator q'' = -w^2 q, one step of a method is a 2x2 matrix with det 1 that
depends on x = dt*w only; the method is stable while |trace| / 2 <= 1.  ``stability_limit``
finds the first x where that fails (leapfrog: exactly 2).  A chain is stable while
dt * w_max stays below it, w_max^2 the largest eigenvalue of M^-1 K(u) with K(u) the contact
stiffnesses of the state (at rest: K').  We bound w_max from below (power iteration: a Rayleigh
quotient, so dt above x/w_low surely makes the linearized chain unstable) and from above
(Gershgorin: below x/w_high it is surely stable).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..physics.chain import Chain
from ..physics.laws import linear_spectrum
from .methods import CORRECTOR, DRIFT, Method, get_method


def step_matrix(method: Method, x: float) -> np.ndarray:
    """One step (tau = x, w = 1, m = 1) of the method on the harmonic oscillator, (q, p)."""
    M = np.eye(2)
    for kind, c in zip(method.kinds, method.coefs):
        if kind == DRIFT:
            S = np.array([[1.0, c * x], [0.0, 1.0]])
        elif kind == CORRECTOR:  # p -= c tau^3 H M^-1 f = p + c x^3 q  (H = 1, f = -q)
            S = np.array([[1.0, 0.0], [c * x ** 3, 1.0]])
        else:
            S = np.array([[1.0, 0.0], [-c * x, 1.0]])
        M = S @ M
    return M


@lru_cache(maxsize=None)
def stability_limit(name: str) -> float:
    """Largest x = dt * w_max for which the method is stable on every x' <= x."""
    m = get_method(name)
    xs = np.arange(1e-3, 8.0, 1e-3)
    for x in xs:
        if abs(np.trace(step_matrix(m, x))) / 2 > 1 + 1e-12:
            lo, hi = x - 1e-3, x  # refine by bisection
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if abs(np.trace(step_matrix(m, mid))) / 2 > 1 + 1e-12:
                    hi = mid
                else:
                    lo = mid
            return lo
    return float(xs[-1])


def _stiffnesses(chain: Chain, u: np.ndarray) -> np.ndarray:
    """Contact stiffnesses k_c at state u, c = 1..N+1 (index 0 unused), from the loop kernel
    the corrector runs (forces._contact_forces_stiffness): the law is written once."""
    from .forces import _contact_forces_stiffness

    c, k = np.zeros(chain.N + 2), np.zeros(chain.N + 2)
    _contact_forces_stiffness(chain.model, np.ascontiguousarray(u, dtype=np.float64), chain.A,
                              chain.invdelta, chain.K, chain.K3, chain.K4, c, k)
    k[0] = 0.0
    return k


def _tridiagonal(chain: Chain, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal d and off-diagonal e of S = M^-1/2 K(u) M^-1/2 (symmetric, tridiagonal)."""
    k = _stiffnesses(chain, u)
    m = chain.masses
    s = 1.0 / np.sqrt(m)
    return (k[1:-1] + k[2:]) / m, -k[2:-1] * s[:-1] * s[1:]


def gershgorin_omega(chain: Chain, u: np.ndarray) -> float:
    """Upper bound on the largest frequency of the chain linearized at u (Gershgorin)."""
    return _gershgorin(*_tridiagonal(chain, u))


def _gershgorin(d: np.ndarray, e: np.ndarray) -> float:
    gersh = d.copy()
    gersh[:-1] += np.abs(e)
    gersh[1:] += np.abs(e)
    return math.sqrt(max(float(gersh.max()), 0.0))


def omega_max_bounds(chain: Chain, u: np.ndarray, iterations: int = 300) -> tuple[float, float]:
    """(lower, upper) bounds on the largest frequency of the chain linearized at state u."""
    d, e = _tridiagonal(chain, u)
    upper = _gershgorin(d, e)
    if upper == 0.0:
        return 0.0, 0.0
    v = np.random.default_rng(0).standard_normal(d.size)
    lam = 0.0
    for _ in range(iterations):
        w = d * v
        w[:-1] += e * v[1:]
        w[1:] += e * v[:-1]
        lam = float(v @ w) / float(v @ v)  # Rayleigh quotient of v: <= lambda_max
        v = w / np.linalg.norm(w)
    return math.sqrt(max(lam, 0.0)), upper


@dataclass(frozen=True)
class DtLimit:
    method: str
    x_limit: float  # stability limit of dt * w_max
    dt_unstable: float  # dt above this is surely unstable (linearized chain)
    dt_safe: float  # dt below this is surely stable

    def describe(self) -> str:
        return (f"{self.method} is linearly stable for dt * w_max < {self.x_limit:.3f}; for this "
                f"chain w_max is in [{self.x_limit / self.dt_unstable:.3f}, "
                f"{self.x_limit / self.dt_safe:.3f}]")


def dt_limit(chain: Chain, u: np.ndarray, method: str) -> DtLimit | None:
    """The dt limits of ``method`` on ``chain`` linearized at ``u``; None without stiffness
    (F = 0 at rest has no linear waves: there only the blow-up check guards the run)."""
    if not linear_spectrum(chain.model) and not np.any(u):
        return None
    lo, hi = omega_max_bounds(chain, u)
    if hi == 0.0:
        return None
    x = stability_limit(method)
    return DtLimit(method, x, x / lo if lo > 0 else math.inf, x / hi)
