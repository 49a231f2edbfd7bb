"""Normal modes of the linearized chain (docs/MODES.md; the formulas: docs/MODEL.md §1 and the
definitions below).  Pure numpy + scipy: no kernels, no I/O.

The walls-fixed linear chain of one realization has the stiffness matrix L (beads 1..N):
L_nn = K_n + K_{n+1}, L_{n,n+1} = L_{n+1,n} = -K_{n+1}, with the harmonic model's K_n (the
Hertz chain with F > 0 linearized at rest: the two share the spectrum).  Its mass-weighted form
D = M^-1/2 L M^-1/2 is symmetric and tridiagonal; D v_k = omega_k^2 v_k, v_k orthonormal,
k = 1..N in increasing omega_k (normalized frequency, units of omega~_c).  The displacement
shape of mode k is phi_k = M^-1/2 v_k.  F = 0 (the sonic vacuum) has no linear spectrum.

Per mode, from v_k alone (the weights w_n = v_{k,n}^2 sum to 1):
    participation   P_k = 1 / sum_n w_n^2                        (sites)
    centre          c_k = sum_n n w_n                            (bead index)
    localization    l_k = sqrt(2 sum_n (n - c_k)^2 w_n)          (sites)
l_k is sqrt(2) times the second-moment width: for an exponentially localized mode,
|v_n| ~ exp(-|n - c| / lambda), it is lambda (sum_x x^2 e^{-2|x|/lambda} / sum_x e^{-2|x|/lambda}
= lambda^2 / 2 in the continuum).  Measured on the whole vector, with no fit.

Modal coordinates of a state (u, p): Q = V^T M^1/2 u, Pi = V^T M^-1/2 p; modal energies
E_k = (Pi_k^2 + omega_k^2 Q_k^2) / 2; spectral entropy S = -sum eps_k ln eps_k with
eps_k = E_k / sum E; the effective fraction of modes xi = e^S / N.
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .build import Chain
from .laws import linear_spectrum

#: bytes of the work arrays of one band of eigenvectors (``mode_statistics``: BAND_ARRAYS
#: arrays of N x b doubles): the modes are reduced band by band, so only O(N) per mode is kept
BAND_BYTES = 512 * 1024 ** 2
#: xi of thermal equipartition for large N: e^(gamma - 1) (mode energies exponentially
#: distributed; gamma is Euler's constant)
XI_EQUIPARTITION = float(np.exp(np.euler_gamma - 1.0))

NO_SPECTRUM = ("chain.precompression: false (F = 0, the sonic vacuum) has no linear spectrum: "
               "normal modes need F > 0 (chain.precompression: true, with any model)")


def check_linear(chain: Chain) -> None:
    """ValueError (one line) for a chain without a linear spectrum (F = 0)."""
    if not linear_spectrum(chain.model):
        raise ValueError(NO_SPECTRUM)


def dynamical_matrix(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """(diagonal, off-diagonal) of D = M^-1/2 L M^-1/2 over beads 1..N: D_nn = (K_n + K_{n+1})
    / m_n, D_{n,n+1} = -K_{n+1} / sqrt(m_n m_{n+1})."""
    check_linear(chain)
    K, invm = chain.K, chain.invm[1:-1]
    d = (K[1:-1] + K[2:]) * invm
    e = -K[2:-1] * np.sqrt(invm[:-1] * invm[1:])
    return d, e


def _omega(lam: np.ndarray) -> np.ndarray:
    return np.sqrt(np.clip(lam, 0.0, None))  # D is positive definite: clip only rounding


def frequencies(chain: Chain) -> np.ndarray:
    """omega_k, k = 1..N, ascending (all eigenvalues of D, O(N^2), no vectors)."""
    from scipy.linalg import eigvalsh_tridiagonal

    d, e = dynamical_matrix(chain)
    if d.size == 1:
        return _omega(d.copy())
    return _omega(eigvalsh_tridiagonal(d, e, lapack_driver="sterf"))


def eigenpairs(chain: Chain, first: int, last: int) -> tuple[np.ndarray, np.ndarray]:
    """(omega, V) of the few modes first..last (1-based, inclusive): V is N x (last - first +
    1), its columns the orthonormal v_k (bisection and inverse iteration, LAPACK stebz +
    stein: O(N) a mode, N x (last - first + 1) doubles; scipy's stemr would allocate N x N)."""
    from scipy.linalg import eigh_tridiagonal

    d, e = dynamical_matrix(chain)
    if d.size == 1:
        return _omega(d.copy()), np.ones((1, 1))
    lam, V = eigh_tridiagonal(d, e, select="i", select_range=(first - 1, last - 1),
                              lapack_driver="stebz")
    return _omega(lam), V


def twisted_vectors(d: np.ndarray, e: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """The unit eigenvectors (columns, N x b) of the symmetric tridiagonal (d, e) for its
    eigenvalues ``lam`` (b of them, accurate to rounding), by twisted factorizations (Dhillon
    and Parlett): T - lam = L+ D+ L+^T = U- D- U-^T, the twist r where
    |gamma_r| = |D+_r - e_r^2 / D-_{r+1}| is least, z_r = 1, z_i = -L+_i z_{i+1} (i < r),
    z_{i+1} = -U-_i z_i (i >= r).  O(N) per vector, every vector of the band at once."""
    N, b = d.size, lam.size
    tiny = np.finfo(np.float64).eps * max(1.0, float(np.abs(d).max()))
    Dp = np.empty((N, b))
    L = np.empty((N - 1, b))
    Dp[0] = d[0] - lam
    for i in range(N - 1):  # L+ D+ L+^T, top down
        piv = np.where(Dp[i] == 0.0, tiny, Dp[i])
        np.divide(e[i], piv, out=L[i])
        Dp[i + 1] = (d[i + 1] - lam) - L[i] * e[i]
    U = np.empty((N - 1, b))
    best, r = np.abs(Dp[N - 1]), np.full(b, N - 1)
    Dm = d[N - 1] - lam
    for i in range(N - 2, -1, -1):  # U- D- U-^T, bottom up; gamma_i on the way
        piv = np.where(Dm == 0.0, tiny, Dm)
        np.divide(e[i], piv, out=U[i])
        g = np.abs(Dp[i] - e[i] * U[i])
        closer = g < best
        best, r = np.where(closer, g, best), np.where(closer, i, r)
        Dm = (d[i] - lam) - U[i] * e[i]
    rows = np.arange(N - 1)[:, None]
    np.negative(L, out=L)
    L[rows >= r] = 1.0  # z_i = prod_{j = i}^{r-1} (-L+_j) above the twist ...
    np.negative(U, out=U)
    U[rows < r] = 1.0  # ... z_{i+1} = prod_{j = r}^{i} (-U-_j) below it
    z = Dp
    z[:-1] = np.cumprod(L[::-1], axis=0)[::-1]
    z[-1] = 1.0
    z[1:] *= np.cumprod(U, axis=0)
    z /= np.sqrt(np.einsum("ij,ij->j", z, z))
    return z


def band_edges(chain: Chain) -> tuple[float, float]:
    """(omega_1, omega_N): the lowest and highest frequency (bisection, O(N))."""
    from scipy.linalg import eigvalsh_tridiagonal

    d, e = dynamical_matrix(chain)
    if d.size == 1:
        w = float(np.sqrt(d[0]))
        return w, w
    lo = eigvalsh_tridiagonal(d, e, select="i", select_range=(0, 0), lapack_driver="stebz")
    hi = eigvalsh_tridiagonal(d, e, select="i", select_range=(d.size - 1, d.size - 1),
                              lapack_driver="stebz")
    return float(_omega(lo)[0]), float(_omega(hi)[0])


def count_below(d: np.ndarray, e: np.ndarray, x: float) -> int:
    """The number of eigenvalues of the symmetric tridiagonal (d, e) below x: the negative
    pivots of the LDL^T factorization of D - x (Sturm count, O(N))."""
    e2 = (e * e).tolist()
    count, q = 0, 1.0
    tiny = 1e-300
    for i, di in enumerate(d.tolist()):
        q = di - x - (e2[i - 1] / q if i else 0.0)
        if q == 0.0:
            q = -tiny
        if q < 0.0:
            count += 1
    return count


def mode_nearest(chain: Chain, omega: float) -> int:
    """The mode k (1..N) whose frequency is nearest ``omega``; ValueError (one line) if omega
    lies outside [omega_1, omega_N] of this chain."""
    w1, wN = band_edges(chain)
    if not w1 <= omega <= wN:
        raise ValueError(f"excitation.frequency {omega:g} lies outside the spectrum "
                         f"[{w1:.6g}, {wN:.6g}] of this realization")
    d, e = dynamical_matrix(chain)
    if d.size == 1:
        return 1
    from scipy.linalg import eigvalsh_tridiagonal

    c = count_below(d, e, omega * omega)  # modes 1..c lie below omega
    lo, hi = max(1, c), min(d.size, c + 1)  # the nearest is c or c + 1
    w = _omega(eigvalsh_tridiagonal(d, e, select="i", select_range=(lo - 1, hi - 1),
                                    lapack_driver="stebz"))
    return lo + int(np.argmin(np.abs(w - omega)))


def choose_mode(chain: Chain, mode: Optional[int] = None,
                frequency: Optional[float] = None) -> tuple[int, float]:
    """(k, omega_k) of the mode ``mode`` (1..N), or of the mode nearest ``frequency``;
    ValueError (one line) for a k outside 1..N or a frequency outside the spectrum."""
    check_linear(chain)
    k = int(mode) if mode is not None else mode_nearest(chain, float(frequency))
    if not 1 <= k <= chain.N:
        raise ValueError(f"excitation.mode must be in 1..N = 1..{chain.N} (got {k})")
    w, _ = eigenpairs(chain, k, k)
    return k, float(w[0])


def mode_shape(chain: Chain, k: int) -> tuple[float, np.ndarray]:
    """(omega_k, phi_k / max_n |phi_{k,n}|) over beads 0..N+1 (walls 0): the displacement
    shape of mode k scaled to a largest entry of +1."""
    N = chain.N
    if not 1 <= k <= N:
        raise ValueError(f"excitation.mode must be in 1..N = 1..{N} (got {k})")
    w, V = eigenpairs(chain, k, k)
    phi = np.zeros(N + 2)
    phi[1:-1] = V[:, 0] * np.sqrt(chain.invm[1:-1])
    big = int(np.argmax(np.abs(phi)))
    return float(w[0]), phi / phi[big]


#: band_shares: beads on either side of the asked ones in the first sub-chain it solves ...
SHARE_MARGIN = 64
#: ... doubled until two successive sub-chains give shares within this of each other
SHARE_SETTLED = 1e-12


def band_shares(chain: Chain, band: float, sites: np.ndarray, kind: str) -> np.ndarray:
    """The share of a single-bead excitation's linear energy that lies in the band of the
    top ``band`` fraction of modes, for each bead of ``sites`` (1-based).  A kick of bead n
    puts E_k = m u-dot^2 v_{k,n}^2 / 2 in mode k: the share is sum_band v_{k,n}^2 (the v_k are
    complete: all modes give 1).  A displacement puts E_k = m u^2 omega_k^2 v_{k,n}^2 / 2: the
    share is sum_band omega_k^2 v_{k,n}^2 / D_nn (sum_k omega_k^2 v_{k,n}^2 = D_nn).

    The band is every mode with omega_k^2 >= lambda_c, lambda_c the (N - nb + 1)-th eigenvalue
    of the whole chain (nb = max(1, round(band N)); bisection, O(N)).  Its modes are summed on
    a sub-chain, the beads of ``sites`` and SHARE_MARGIN on either side (the principal block of
    D): the highest modes of a disordered chain are localized within a few sites
    (docs/MODES.md), so a margin much longer than their localization length leaves their
    weights at the sites unchanged.  The margin is doubled until two successive sub-chains
    agree to SHARE_SETTLED, or the sub-chain is the whole chain (then the shares are exact)."""
    from scipy.linalg import eigh_tridiagonal, eigvalsh_tridiagonal

    if kind not in ("displacement", "momentum"):
        raise ValueError(f"band shares are those of a displacement or a momentum excitation "
                         f"(got {kind})")
    d, e = dynamical_matrix(chain)
    N = d.size
    rows = np.asarray(sites, dtype=np.int64) - 1
    nb = max(1, min(N, int(round(band * N))))
    if N == 1:
        return np.ones(rows.size)
    lam_c = eigvalsh_tridiagonal(d, e, select="i", select_range=(N - nb, N - nb),
                                 lapack_driver="stebz")[0]
    margin, last = SHARE_MARGIN, None
    while True:
        a, b = max(0, int(rows.min()) - margin), min(N, int(rows.max()) + margin + 1)
        if a == 0 and b == N:  # the whole chain: its band alone (O(N nb), no N x N)
            return _whole_chain_shares(d, e, nb, rows, kind)
        lam, V = eigh_tridiagonal(d[a:b], e[a:b - 1])
        top = lam >= lam_c
        w = V[rows - a][:, top] ** 2
        share = ((w * lam[top]).sum(axis=1) / d[rows] if kind == "displacement"
                 else w.sum(axis=1))
        if (top.any() and last is not None
                and np.max(np.abs(share - last)) <= SHARE_SETTLED):
            return share  # settled, and on modes of the band (a sub-chain without any: grow)
        last, margin = share, 2 * margin


def _whole_chain_shares(d: np.ndarray, e: np.ndarray, nb: int, rows: np.ndarray,
                        kind: str) -> np.ndarray:
    """band_shares on the whole chain: the band's eigenvalues by bisection, its vectors by
    twisted factorizations in bands of ``band_size``."""
    from scipy.linalg import eigvalsh_tridiagonal

    N = d.size
    lam = eigvalsh_tridiagonal(d, e, select="i", select_range=(N - nb, N - 1),
                               lapack_driver="stebz")
    share = np.zeros(rows.size)
    b = band_size(N)
    for a in range(0, nb, b):
        chunk = lam[a:a + b]
        w = twisted_vectors(d, e, chunk)[rows] ** 2
        share += (w * chunk).sum(axis=1) if kind == "displacement" else w.sum(axis=1)
    return share / d[rows] if kind == "displacement" else share


def overlap_site(chain: Chain, centre: int, within: int, band: float, pick: str,
                 kind: str) -> tuple[int, float]:
    """(n, share) of the bead among centre - within .. centre + within whose excitation puts
    the largest (``pick`` "most") or smallest ("least") share of its linear energy into the
    top ``band`` of the spectrum (band_shares), shares within SHARE_SETTLED counted equal and
    the nearest to the centre taken among equal ones."""
    sites = np.arange(centre - within, centre + within + 1)
    share = band_shares(chain, band, sites, kind)
    # compared at the shares' accuracy, SHARE_SETTLED: beads within it of each other are
    # equal (their order is rounding, which may differ between LAPACK builds), and of equal
    # beads the one nearest the centre is taken (then the lower)
    level = np.round(share / SHARE_SETTLED)
    best = level.max() if pick == "most" else level.min()
    tied = np.flatnonzero(level == best)
    i = int(tied[np.argmin(np.abs(sites[tied] - centre))])
    return int(sites[i]), float(share[i])


# -- the statistics of every mode, band by band ------------------------------------------------

@dataclass(frozen=True)
class ModeStatistics:
    """Per mode k = 1..N: omega_k, P_k, centre c_k (bead index), localization length l_k
    (sites); ``shapes`` (N x N+2, row k-1 is v_k over beads 0..N+1) only on request."""

    frequency: np.ndarray
    participation: np.ndarray
    centre: np.ndarray
    localization_length: np.ndarray
    shapes: Optional[np.ndarray] = None


def reduce_vectors(V: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, centre, localization length) of the columns of V (unit vectors over beads 1..N)."""
    w = V * V
    w /= w.sum(axis=0)  # orthonormal to rounding: make the weights sum to 1 exactly
    n = np.arange(1, V.shape[0] + 1, dtype=np.float64)[:, None]
    P = 1.0 / np.sum(w * w, axis=0)
    c = np.sum(n * w, axis=0)
    ell = np.sqrt(2.0 * np.sum((n - c) ** 2 * w, axis=0))
    return P, c, ell


#: work arrays of N x b doubles a band holds at once (twisted_vectors and reduce_vectors)
BAND_ARRAYS = 5


def band_size(N: int, band_bytes: int = BAND_BYTES) -> int:
    """Eigenvectors per band: as many as BAND_ARRAYS arrays of N x b doubles in
    ``band_bytes``, at least 1, at most N."""
    return int(max(1, min(N, band_bytes // (BAND_ARRAYS * 8 * max(N, 1)))))


def mode_statistics(chain: Chain, shapes: bool = False,
                    band_bytes: int = BAND_BYTES) -> ModeStatistics:
    """omega_k, P_k, c_k and l_k of every mode: every eigenvalue at once (LAPACK sterf,
    O(N^2)), then the eigenvectors in bands of ``band_size`` (twisted_vectors, O(N) each),
    each band reduced at once; ``shapes``: keep every v_k too (N^2 doubles)."""
    from scipy.linalg import eigvalsh_tridiagonal

    N = chain.N
    d, e = dynamical_matrix(chain)
    lam = d.copy() if N == 1 else eigvalsh_tridiagonal(d, e, lapack_driver="sterf")
    b = band_size(N, band_bytes)
    out = {k: np.empty(N) for k in ("P", "c", "l")}
    kept = np.zeros((N, N + 2)) if shapes else None
    for a in range(0, N, b):
        s = slice(a, min(N, a + b))
        V = np.ones((1, 1)) if N == 1 else twisted_vectors(d, e, lam[s])
        out["P"][s], out["c"][s], out["l"][s] = reduce_vectors(V)
        if kept is not None:
            kept[s, 1:-1] = V.T
        del V
    return ModeStatistics(_omega(lam), out["P"], out["c"], out["l"], kept)


# -- mode space: the dense basis and the projection of a state ---------------------------------

def basis_bytes(N: int) -> int:
    """Bytes of a dense ModeBasis of N beads: V (N^2 doubles) and a few vectors."""
    return 8 * N * N + 6 * 8 * (N + 2)


class ModeBasis:
    """Every mode of one chain at once: omega (N), V (N x N, columns v_k) and M^(+-1/2).
    ``energies(u, p)`` projects a state (arrays over beads 0..N+1): O(N^2)."""

    def __init__(self, chain: Chain):
        from scipy.linalg import eigh_tridiagonal

        d, e = dynamical_matrix(chain)
        if d.size == 1:
            lam, V = d.copy(), np.ones((1, 1))
        else:
            lam, V = eigh_tridiagonal(d, e, lapack_driver="stemr")
        self.omega = _omega(lam)
        self.V = V
        self.inv_sqrt_m = np.sqrt(chain.invm[1:-1])
        self.sqrt_m = 1.0 / self.inv_sqrt_m

    @property
    def N(self) -> int:
        return self.omega.size

    def coordinates(self, u: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q, Pi) = (V^T M^1/2 u, V^T M^-1/2 p) over beads 1..N."""
        Q = self.V.T @ (self.sqrt_m * u[1:-1])
        Pi = self.V.T @ (self.inv_sqrt_m * p[1:-1])
        return Q, Pi

    def energies(self, u: np.ndarray, p: np.ndarray) -> np.ndarray:
        """E_k = (Pi_k^2 + omega_k^2 Q_k^2) / 2, k = 1..N (normalized energy)."""
        Q, Pi = self.coordinates(u, p)
        return 0.5 * (Pi * Pi + (self.omega * Q) ** 2)


_CACHE: dict = {}
_LOCK = threading.Lock()


def basis(chain: Chain) -> ModeBasis:
    """The ModeBasis of ``chain``, computed once and kept while the chain lives (an attempt of
    a realization holds its chain: its observables share one basis)."""
    key = id(chain)
    with _LOCK:
        hit = _CACHE.get(key)
        if hit is not None and hit[0]() is chain:
            return hit[1]
    b = ModeBasis(chain)
    with _LOCK:
        _CACHE[key] = (weakref.ref(chain), b)
        weakref.finalize(chain, _CACHE.pop, key, None)
    return b


def spectral_entropy(E: np.ndarray) -> float:
    """S = -sum_k eps_k ln eps_k, eps_k = E_k / sum E (0 ln 0 = 0); NaN if sum E is not > 0."""
    E = np.asarray(E, dtype=np.float64)
    total = E.sum()
    if not total > 0:
        return float("nan")
    eps = E[E > 0] / total
    eps = eps[eps > 0]  # a share below the smallest double: it adds 0
    return float(-np.sum(eps * np.log(eps)))


def mode_fraction(E: np.ndarray) -> float:
    """xi = e^S / N: the effective fraction of modes that share the energy (1: all equally;
    e^(gamma - 1) ~ 0.655: thermal equipartition)."""
    return fraction_of_entropy(spectral_entropy(E), np.asarray(E).size)


def fraction_of_entropy(S: float, N: int) -> float:
    """xi = e^S / N from the spectral entropy S of N modes (mode_fraction's last step)."""
    return float(np.exp(S) / N)
