"""Deviation vectors the stepper carries along the orbit (tangent dynamics, docs/CHAOS.md):
``Tangent``, one vector and the logarithm of the norms divided out of it (the maximum
Lyapunov exponent); ``TangentSet``, k vectors kept orthonormal by repeated Gram-Schmidt (QR)
with the triangular factors accumulated — the first k Lyapunov exponents (Benettin) and the
alignment indices GALI_m (m <= k) and SALI of the vectors the QR never touched.

No numba, no I/O.  Every sum is numpy's pairwise sum over all beads 0..N+1 and every logarithm
the C library's, not BLAS or numpy's CPU-dispatched ones: the numbers are the same on every
machine and with the window on or off (docs/USER_GUIDE.md, "Long runs").
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np


def _dot(a_u, a_p, b_u, b_p) -> float:
    return float(np.sum(a_u * b_u)) + float(np.sum(a_p * b_p))


class Tangent:
    """A deviation vector w = (du, dp) of the orbit (p = m du/dt, normalized units) and the
    logarithm of the norms divided out of it so far: ln ||w(t)|| / ||w(0)|| = log_norm +
    ln ||w||, with ||w||^2 = sum_n (du_n^2 + dp_n^2) over beads 1..N (walls are 0).

    w is linear in w(0), so dividing it by its norm changes nothing but the bookkeeping: it is
    renormalized whenever its norm leaves SAFE (checked after every advance, i.e. at least
    every BLOWUP_CHECK_STEPS steps) and at every sample (``renormalize``)."""

    SAFE = (1e-100, 1e100)
    #: the names of its arrays in a realization's saved state
    STATE = ("_du", "_dp", "_log_norm")
    check_time: Optional[float] = None  # no checks between the advances the driver makes

    def __init__(self, du: np.ndarray, dp: np.ndarray, log_norm: float = 0.0):
        self.du, self.dp, self.log_norm = du, dp, float(log_norm)

    @property
    def vectors(self) -> int:
        return 1

    def norm(self) -> float:
        # numpy's pairwise sums, not np.dot: BLAS picks its kernel (and its order of
        # summation) by the CPU; the pairwise order is fixed (docs/USER_GUIDE.md, "Long runs")
        return math.sqrt(float(np.sum(self.du * self.du)) + float(np.sum(self.dp * self.dp)))

    def renormalize(self) -> float:
        """Divide w by its norm and add ln ||w|| to log_norm; return ln ||w(t)|| / ||w(0)||."""
        n = self.norm()
        if n > 0 and np.isfinite(n):
            self.du /= n
            self.dp /= n
            self.log_norm += math.log(n)  # the C library's, not numpy's CPU-dispatched log
        else:
            self.log_norm = np.nan
        return self.log_norm

    def keep_safe(self) -> None:
        n = self.norm()
        if not self.SAFE[0] < n < self.SAFE[1]:
            self.renormalize()

    def saved(self) -> dict:
        return {"_du": self.du, "_dp": self.dp, "_log_norm": np.array(self.log_norm)}

    def restore(self, state: dict) -> None:
        self.du[:], self.dp[:] = state["_du"], state["_dp"]
        self.log_norm = float(state["_log_norm"])


class TangentSet:
    """k deviation vectors, rows of ``du``, ``dp`` (k, N+2), followed together (one
    stiffness computation moves them all, forces.kick_tangent).

    Let W(t) = [w_1 .. w_k] be the vectors evolved from W(0) by the tangent map alone.  The
    set holds Q, k orthonormal vectors, with W = Q R_acc diag(s), R_acc upper triangular
    (s: column scales, which no alignment index sees).  ``orthonormalize`` (modified
    Gram-Schmidt, done twice for accuracy) writes the evolved Q as Q' R and accumulates:

    - ``log_r`` += ln R_ii: the first k finite-time Lyapunov exponents are log_r / t
      (Benettin's method; in decreasing order as t grows);
    - C <- R C with its columns scaled to unit norm (``C``: R_acc with unit columns), so that
      the unit vectors w_j / ||w_j|| are Q c_j.  GALI_m, the volume of the parallelepiped of
      the first m unit vectors (the product of the singular values of their matrix), is then
      |det C[:m, :m]| = prod_{i <= m} |C_ii| (C is triangular), and SALI = min ||w^_1 +- w^_2||
      = |C_22| sqrt(2 / (1 + |C_12|)).  ln |C_ii| is carried on its own (``log_diag``), so
      that GALI is resolved far below the round-off (~1e-16) at which the unit vectors
      themselves become parallel in floating point.

    The vectors are orthonormalized at least every ``check_time`` (normalized time): between
    two, the fastest vector outgrows the slowest by at most exp((sigma_1 - sigma_k)
    check_time) (sigma_k >= 0 for k <= N; for k > N up to exp(2 sigma_1 check_time)), so the
    directions the QR keeps apart never sink into round-off (for sigma_1 < 0.4, at most about
    4 decades of the 16)."""

    check_time = 10.0
    STATE = ("_gali_du", "_gali_dp", "_gali_log_r", "_gali_c", "_gali_log_diag")

    def __init__(self, du: np.ndarray, dp: np.ndarray, orthonormal: bool = False):
        """W(0) = the rows of du, dp (k, N+2), C-contiguous (the stepper moves them through
        flat views).  ``orthonormal``: W(0) is their Gram-Schmidt basis instead (GALI(0) = 1);
        otherwise the angles between the rows given count (GALI(0) their volume)."""
        if du.ndim != 2 or du.shape != dp.shape or not (du.flags.c_contiguous
                                                        and dp.flags.c_contiguous):
            raise ValueError("TangentSet: du and dp must be C-contiguous arrays (k, N+2) of "
                             "the same shape")
        self.du, self.dp = du, dp
        k = du.shape[0]
        self.log_r = np.zeros(k)
        self.C = np.eye(k)
        self.log_diag = np.zeros(k)
        R = self._gram_schmidt()
        if not orthonormal:  # C starts as R of W(0): the angles between the rows count
            self._accumulate(R)
        self.log_r[:] = 0.0  # ln ||w_j(0)|| is not growth

    @property
    def vectors(self) -> int:
        return self.du.shape[0]

    def norms(self) -> np.ndarray:
        return np.array([math.sqrt(_dot(u, p, u, p)) for u, p in zip(self.du, self.dp)])

    def _gram_schmidt(self) -> np.ndarray:
        """Q R of the rows in place (Q replaces them); R, upper triangular, R_ii > 0."""
        k = self.vectors
        R = np.zeros((k, k))
        du, dp = self.du, self.dp
        for j in range(k):
            for _ in range(2):  # twice is enough (Giraud, Langou & Rozloznik 2005)
                for i in range(j):
                    r = _dot(du[i], dp[i], du[j], dp[j])
                    du[j] -= r * du[i]
                    dp[j] -= r * dp[i]
                    R[i, j] += r
            n = math.sqrt(_dot(du[j], dp[j], du[j], dp[j]))
            if not (n > 0 and math.isfinite(n)):
                R[j, j] = np.nan
                continue
            du[j] /= n
            dp[j] /= n
            R[j, j] = n
        return R

    def _accumulate(self, R: np.ndarray) -> None:
        k = self.vectors
        C = np.zeros((k, k))
        for i in range(k):  # C <- R C, both upper triangular (fixed order: no BLAS)
            for j in range(i, k):
                C[i, j] = math.fsum(R[i, l] * self.C[l, j] for l in range(i, j + 1))
        with np.errstate(all="ignore"):
            logs = np.array([math.log(x) if x > 0 else np.nan for x in np.diag(R)])
        self.log_r += logs
        log_diag = self.log_diag + logs
        for j in range(k):  # unit columns: the scale of w_j is no alignment
            # ln of every entry of column j, the diagonal's from its own logarithm (it may have
            # underflowed); the norm and the scaling in logarithms, so nothing under- or
            # overflows whatever the entries' scales
            logs_j = [math.log(abs(C[i, j])) if C[i, j] != 0.0 else -math.inf
                      for i in range(j)] + [log_diag[j]]
            if any(math.isnan(x) for x in logs_j) or any(math.isnan(C[i, j]) for i in range(j)):
                C[:j + 1, j] = np.nan
                log_diag[j] = np.nan
                continue
            top = max(logs_j)
            log_n = top + 0.5 * math.log(math.fsum(math.exp(2.0 * (x - top)) for x in logs_j))
            for i in range(j):
                C[i, j] = math.copysign(math.exp(logs_j[i] - log_n), C[i, j]) \
                    if C[i, j] != 0.0 else 0.0
            log_diag[j] -= log_n
            C[j, j] = math.exp(log_diag[j])
        self.C, self.log_diag = C, log_diag

    def orthonormalize(self) -> None:
        """Replace the vectors by their Gram-Schmidt basis and accumulate its R (see above)."""
        self._accumulate(self._gram_schmidt())

    def keep_safe(self) -> None:
        self.orthonormalize()

    def lyapunov_spectrum(self, t: float) -> np.ndarray:
        """The first k finite-time Lyapunov exponents at time t > 0 (call orthonormalize first)."""
        return self.log_r / t

    def log_gali(self, m: int) -> float:
        """ln GALI_m of the first m vectors (call orthonormalize first); -inf never: a
        volume below the smallest double is still its logarithm."""
        return float(np.sum(self.log_diag[:m]))

    def sali(self) -> float:
        c12 = abs(self.C[0, 1])
        return math.exp(self.log_diag[1]) * math.sqrt(2.0 / (1.0 + c12))

    def saved(self) -> dict:
        return {"_gali_du": self.du, "_gali_dp": self.dp, "_gali_log_r": self.log_r,
                "_gali_c": self.C, "_gali_log_diag": self.log_diag}

    def restore(self, state: dict) -> None:
        self.du[:], self.dp[:] = state["_gali_du"], state["_gali_dp"]
        self.log_r[:] = state["_gali_log_r"]
        self.C = np.array(state["_gali_c"], dtype=np.float64)
        self.log_diag = np.array(state["_gali_log_diag"], dtype=np.float64)
