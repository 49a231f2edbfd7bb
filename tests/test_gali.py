"""GALI, SALI and the Lyapunov spectrum (docs/CHAOS.md, "GALI and SALI"), against results that
do not come from granchain's kernels:

- the QR bookkeeping (tangents.TangentSet) against hand-made vectors and a diagonal map whose
  alignment indices follow in closed form, far below the smallest double;
- Liouville: the tangent map of a splitting is symplectic, so the 2N exponents sum to 0 and
  GALI_2N = 1 / prod ||w_j|| of unit vectors;
- the harmonic chain (an N-torus): GALI_k of order 1 for k <= N;
- a chaotic chain: GALI_2 falls as exp(-(sigma_1 - sigma_2) t);
- GALI_m and SALI against scipy's DOP853 on the orbit and several variational vectors written
  here in numpy, with the singular values of the unit vectors' matrix;
- the run rows: spec checks, window on and off, a stop and resume; the analysis on hand-made
  arrays.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granular_cli import spec_from_dict
from granular_cli.initial import initial_state, make_chain
from granular_cli.observe.gali import DEFAULT_INITIAL, DEFAULT_ORDERS, initial_vectors
from granular_cli.realization import run_realization
from granular_cli.spec import SpecError
from granular_cli.stepper import Stepper, Tangent, TangentSet

from conftest import StopAt, paper_chain, small_spec


def _gali_spec(**over):
    base = {"integration.method": "ABA864", "integration.dt": 0.05,
            "observe.gali": {"orders": [2, 3]}}
    base.update(over)
    return spec_from_dict(small_spec(**base))


def _direct(du, dp, m):
    """GALI_m of the first m rows by the singular values of the matrix of unit vectors."""
    W = np.concatenate([du[:m], dp[:m]], axis=1)
    W = W / np.linalg.norm(W, axis=1, keepdims=True)
    return float(np.prod(np.linalg.svd(W, compute_uv=False)))


# -- the bookkeeping ------------------------------------------------------------------------

def test_two_vectors_at_an_angle_by_hand():
    """w1 = e1, w2 = (cos t, sin t) in the (du_1, du_2) plane, t = 0.3 (orthonormal=False: the
    angle counts): GALI_2 = sin 0.3, SALI = ||w1 - w2|| = 2 sin 0.15; w2 scaled by 7 changes
    neither."""
    du, dp = np.zeros((2, 5)), np.zeros((2, 5))
    du[0, 1] = 1.0
    du[1, 1], du[1, 2] = 7 * math.cos(0.3), 7 * math.sin(0.3)
    ts = TangentSet(du, dp)
    assert math.exp(ts.log_gali(2)) == pytest.approx(math.sin(0.3), rel=1e-14)
    assert ts.sali() == pytest.approx(2 * math.sin(0.15), rel=1e-14)
    assert ts.log_r == pytest.approx([0.0, 0.0])  # the initial norms are no growth
    # and the rows are now orthonormal
    assert np.allclose(du @ du.T + dp @ dp.T, np.eye(2), atol=1e-15)


def test_orthonormal_start_has_gali_one():
    du, dp = np.zeros((3, 6)), np.zeros((3, 6))
    du[0, 1], du[1, 1], du[1, 2], dp[2, 4] = 1.0, 1.0, 1.0, 2.0
    ts = TangentSet(du, dp, orthonormal=True)
    assert [ts.log_gali(m) for m in (2, 3)] == [0.0, 0.0]
    assert ts.sali() == pytest.approx(math.sqrt(2), rel=1e-15)


def _log_norm(x):
    """ln ||x|| of a vector given as ln|x_i| (NaN-free: -inf for zeros)."""
    big = max(x)
    return big + 0.5 * math.log(sum(math.exp(2 * (v - big)) for v in x))


@pytest.mark.parametrize("n", [1, 5, 40, 200, 400])
def test_diagonal_map_closed_form(n):
    """w -> A w with A = diag(e^3, e, e^-1) on du_1..du_3, n times, orthonormalized after each:
    sigma = (3, 1) exactly; GALI_2 of a = (1, 2, 3), b = (2, -1, 1) is ||A^n a x A^n b|| /
    (||A^n a|| ||A^n b||), worked out here in logarithms: at n = 400 it is e^-800 ~ 1e-348,
    below the smallest double, and the set still gives its logarithm."""
    a, b = np.array([1.0, 2.0, 3.0]), np.array([2.0, -1.0, 1.0])
    du, dp = np.zeros((2, 5)), np.zeros((2, 5))
    du[0, 1:4], du[1, 1:4] = a, b
    ts = TangentSet(du, dp)
    g = np.array([3.0, 1.0, -1.0])
    for _ in range(n):
        du[:, 1:4] *= np.exp(g)
        ts.orthonormalize()
    la = [math.log(abs(x)) + n * e for x, e in zip(a, g)]  # ln |(A^n a)_i|
    lb = [math.log(abs(x)) + n * e for x, e in zip(b, g)]
    # (A^n a x A^n b)_k = e^{n (g_i + g_j)} (a_i b_j - a_j b_i), (i, j) = (2,3), (3,1), (1,2)
    cross = [math.log(abs(a[i] * b[j] - a[j] * b[i])) + n * (g[i] + g[j])
             for i, j in ((1, 2), (2, 0), (0, 1))]
    want = _log_norm(cross) - _log_norm(la) - _log_norm(lb)
    assert ts.log_gali(2) == pytest.approx(want, rel=1e-12, abs=1e-12)
    if n >= 40:  # sigma_1, sigma_2 from the accumulated R: (3, 1) up to the start's O(1/n)
        assert ts.lyapunov_spectrum(n) == pytest.approx([3.0, 1.0], abs=3.0 / n)
    # SALI = GALI_2 sqrt(2 / (1 + |cos|)) -> GALI_2 as the vectors align (while a double)
    if 40 <= n <= 200:
        assert math.log(ts.sali()) == pytest.approx(want, abs=1e-12)


# -- Liouville, the torus, chaos ---------------------------------------------------------------

def _stepped(spec, realization, t, every):
    """(times, [log GALI_m per order], spectra, set) of a chain advanced by hand."""
    ch = make_chain(spec, realization)
    u, p = initial_state(spec, ch)
    ts = initial_vectors(spec, ch, realization)
    st = Stepper(ch, spec.integration.method, spec.integration.dt)
    st.follow(ts)
    out = []
    steps = int(round(every / spec.integration.dt))
    for j in range(1, int(round(t / every)) + 1):
        st.advance(u, p, steps, (j - 1) * steps)
        ts.orthonormalize()
        tj = j * steps * spec.integration.dt
        out.append((tj, [ts.log_gali(m) for m in spec.observe.gali.orders],
                    ts.lyapunov_spectrum(tj).copy()))
    return out, ts, ch


def test_full_spectrum_sums_to_zero_liouville():
    """The splitting's tangent map is symplectic (det 1): with k = 2N vectors the exponents sum
    to 0 at every time (prod R_ii = |det| = 1), and GALI_2N = 1 / prod ||w_j(t)|| of the unit
    w_j(0): ln GALI_2N = -sum_j ln ||w_j||, i.e. minus the sum of the logs of the column norms
    of R_acc.  A chaotic 6-bead Hertz chain (u = 10)."""
    N = 6
    spec = _gali_spec(**{"chain.N": N, "excitation.amplitude": 10.0, "integration.dt": 0.02,
                         "observe.gali": {"orders": [2, 2 * N], "initial": "random",
                                          "half_width": 3}})
    rows, ts, _ = _stepped(spec, 0, 200.0, 10.0)
    for t, _, sigma in rows:
        assert abs(sigma.sum()) * t < 1e-9
    sigma = rows[-1][2]
    assert sigma[0] > 0.02  # chaotic: the comparison means something
    # the largest and the smallest pair up, sigma_1 = -sigma_2N (to the finite time's 10 %)
    assert sigma[-1] == pytest.approx(-sigma[0], rel=0.1)


def test_harmonic_chain_gali_of_order_one_up_to_n():
    """The disordered harmonic chain is linear, its motion on an N-torus with no shear: the
    deviation vectors stay bounded and never align, GALI_k stays of order 1 for k <= N
    (here 8 beads, k = 2, 4, 8, t to 5000)."""
    spec = _gali_spec(**{"model": "harmonic", "chain.N": 8, "integration.dt": 0.05,
                         "observe.gali": {"orders": [2, 4, 8], "initial": "random",
                                          "half_width": 4}})
    rows, _, _ = _stepped(spec, 0, 5000.0, 50.0)
    worst = np.min([g for _, g, _ in rows], axis=0)
    assert np.all(worst > math.log(1e-4)), worst
    late = [g for t, g, _ in rows if t > 2500]
    assert np.all(np.min(late, axis=0) > math.log(1e-4))  # no decay with time


def test_chaotic_chain_gali2_falls_at_the_gap_of_the_exponents():
    """A chaotic 4-bead Hertz chain (u = 10, F > 0): over 1000 < t <= 4000, ln GALI_2 falls as
    -(sigma_1 - sigma_2) t and ln GALI_3 as -((sigma_1 - sigma_2) + (sigma_1 - sigma_3)) t,
    the exponents those of the same interval (sigma_i(t) t - sigma_i(1000) 1000) / (t - 1000)
    (the finite-time values still move by 10 % over it)."""
    spec = _gali_spec(**{"chain.N": 4, "excitation.amplitude": 10.0, "integration.dt": 0.02,
                         "observe.gali": {"orders": [2, 3], "initial": "random",
                                          "half_width": 4}})
    rows, _, _ = _stepped(spec, 0, 4000.0, 20.0)
    t = np.array([r[0] for r in rows])
    lg = np.array([r[1] for r in rows])  # (time, order)
    growth = np.array([r[2] * r[0] for r in rows])  # sum of ln R_ii
    sel = t > 1000
    s = (growth[-1] - growth[np.flatnonzero(sel)[0] - 1]) / (t[-1] - t[np.flatnonzero(sel)[0] - 1])
    assert s[0] - s[1] > 0.01  # distinct exponents: a decay to measure (measured 0.015)
    slope2 = np.polyfit(t[sel], lg[sel, 0], 1)[0]
    slope3 = np.polyfit(t[sel], lg[sel, 1], 1)[0]
    assert slope2 == pytest.approx(-(s[0] - s[1]), rel=0.1)
    assert slope3 == pytest.approx(-((s[0] - s[1]) + (s[0] - s[2])), rel=0.1)
    assert lg[-1, 0] < math.log(1e-8)  # GALI_2 has told chaos by t = 4000


# -- against DOP853 on several variational vectors ------------------------------------------------

class Variations:
    """Eq. 1 and k variational vectors in numpy, y = (u, v, du_1, dv_1, ..., du_k, dv_k) of
    beads 1..N: m v' = F_n - F_{n+1}, F_c = A_c [d_c + x_c]_+^(3/2); m dv' = dF_n - dF_{n+1},
    dF_c = (3/2) A_c [d_c + x_c]_+^(1/2) (du_{c-1} - du_c); the vectors' dp = m dv."""

    def __init__(self, radii, alpha, precompression, k):
        self.A, self.d, self.m = paper_chain(radii, alpha, precompression)
        self.n, self.k = self.m.size, k

    def rhs(self, t, y):
        n = self.n
        u, v = y[:n], y[n:2 * n]
        U = np.concatenate([[0.0], u, [0.0]])
        o = np.maximum(self.d + U[:-1] - U[1:], 0.0)
        F = self.A * o ** 1.5
        stiff = 1.5 * self.A * np.sqrt(o)
        out = [v, (F[:-1] - F[1:]) / self.m]
        for j in range(self.k):
            du = y[(2 + 2 * j) * n:(3 + 2 * j) * n]
            dv = y[(3 + 2 * j) * n:(4 + 2 * j) * n]
            dF = stiff * np.diff(np.concatenate([[0.0], du, [0.0]])) * -1.0
            out += [dv, (dF[:-1] - dF[1:]) / self.m]
        return np.concatenate(out)

    def vectors(self, u0, v0, du0, dv0, times):
        """(du, dp) of the k vectors at each time: arrays (times, k, N)."""
        y0 = np.concatenate([u0, v0] + [x for j in range(self.k) for x in (du0[j], dv0[j])])
        s = solve_ivp(self.rhs, (0.0, times[-1]), y0, method="DOP853", rtol=1e-12, atol=1e-14,
                      t_eval=times)
        assert s.success
        n, k = self.n, self.k
        Y = s.y.T.reshape(len(times), 2 + 2 * k, n)
        return Y[:, 2::2], Y[:, 3::2] * self.m


@pytest.mark.parametrize("prec,amp", [(True, 10.0), (False, 1.0)])
def test_gali_and_sali_against_dop853_several_vectors(prec, amp):
    """GALI_2, GALI_3, GALI_4 and SALI of ABA864 against the singular values and norms of four
    variational vectors integrated by DOP853 (rtol 1e-12), 12 beads, t <= 60: agreement to
    1e-4 relative at dt = 0.0025 (measured <= 3e-5), and closer than at dt = 0.005 (measured
    3x with F > 0): gaps open at these amplitudes (F = 0: contacts close), where the stiffness
    is not smooth and the method's order drops (docs/CHAOS.md, "Validation")."""
    spec = _gali_spec(**{"chain.N": 12, "chain.precompression": prec,
                         "excitation.amplitude": amp,
                         "observe.gali": {"orders": [2, 3, 4], "initial": "random",
                                          "half_width": 3}})
    ch = make_chain(spec, 0)
    u0, p0 = initial_state(spec, ch)
    first = initial_vectors(spec, ch, 0)
    ref = Variations(ch.radii, 2.0, prec, 4)
    inner = slice(1, -1)
    times = np.array([10.0, 20.0, 40.0, 60.0])
    rdu, rdp = ref.vectors(u0[inner], p0[inner] * ch.invm[inner], first.du[:, inner],
                           first.dp[:, inner] * ch.invm[inner], times)
    worst, moved = {}, 0.0
    for dt in (0.005, 0.0025):
        ts = initial_vectors(spec, ch, 0)
        st = Stepper(ch, "ABA864", dt)
        st.follow(ts)
        u, p = u0.copy(), p0.copy()
        done, errs = 0, []
        for i, t in enumerate(times):
            n = int(round(t / dt))
            st.advance(u, p, n - done, done)
            done = n
            ts.orthonormalize()
            for m in (2, 3, 4):
                want = _direct(rdu[i], rdp[i], m)
                errs.append(abs(math.exp(ts.log_gali(m)) / want - 1))
                moved = max(moved, -math.log10(want))
            a, b = (np.concatenate([rdu[i, j], rdp[i, j]]) for j in (0, 1))
            a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
            errs.append(abs(ts.sali() / min(np.linalg.norm(a + b), np.linalg.norm(a - b)) - 1))
        worst[dt] = max(errs)
    assert worst[0.0025] < 1e-4
    if prec:
        assert worst[0.0025] < worst[0.005] / 2
    assert moved > 0.3  # the vectors did turn towards each other


# -- the run rows ------------------------------------------------------------------------------

def test_defaults_and_constants_pinned():
    """The defaults docs/CHAOS.md states (orders [2, 3], initial random, half_width 10) and
    the orthonormalization every 10 time units (their sentences: tests/test_docs.py)."""
    assert DEFAULT_ORDERS == (2, 3) and DEFAULT_INITIAL == "random"
    spec = spec_from_dict(small_spec(**{"integration.method": "ABA864", "observe.gali": {}}))
    g = spec.observe.gali
    assert (g.orders, g.initial, g.half_width) == ([2, 3], "random", 10)
    assert TangentSet.check_time == 10.0


def test_sites_start_on_consecutive_beads():
    spec = _gali_spec(**{"observe.gali": {"orders": [2, 4], "initial": "sites"}})
    ch = make_chain(spec, 0)
    ts = initial_vectors(spec, ch, 0)
    n0 = spec.site
    assert [int(np.flatnonzero(r)[0]) for r in ts.du] == [n0, n0 + 1, n0 + 2, n0 + 3]
    assert np.count_nonzero(ts.du) == 4 and np.count_nonzero(ts.dp) == 0


def test_random_start_is_orthonormal_local_and_its_own_stream():
    spec = _gali_spec(**{"observe.gali": {"orders": [3], "half_width": 2},
                         "observe.lyapunov": {"initial": "random", "half_width": 2}})
    ch = make_chain(spec, 1)
    ts = initial_vectors(spec, ch, 1)
    G = ts.du @ ts.du.T + ts.dp @ ts.dp.T
    assert np.allclose(G, np.eye(3), atol=1e-14)
    n0 = spec.site
    nz = np.flatnonzero(np.any(ts.du != 0, axis=0))
    assert nz.min() == n0 - 2 and nz.max() == n0 + 2
    from granular_cli.observe.lyapunov import initial_tangent
    w = initial_tangent(spec, ch, 1)  # observe.lyapunov's vector comes from another stream
    assert abs(float(ts.du[0] @ w.du + ts.dp[0] @ w.dp)) < 0.99
    assert not np.array_equal(ts.du, initial_vectors(spec, ch, 2).du)
    assert np.array_equal(ts.du, initial_vectors(spec, ch, 1).du)


@pytest.mark.parametrize("gali,match", [
    ({"orders": [1, 2]}, "distinct integers >= 2"),
    ({"orders": [2, 2]}, "distinct integers >= 2"),
    ({"orders": [2, 81]}, "phase space of dimension 2N = 80"),
    ({"orders": [2, 30], "initial": "sites"}, "past bead N = 40"),
    ({"orders": [2, 9], "half_width": 1}, "span at most 6 directions"),
])
def test_spec_refuses_bad_orders(gali, match):
    with pytest.raises(SpecError, match=match):
        _gali_spec(**{"chain.N": 40, "observe.gali": gali})


def test_spec_refuses_what_has_no_tangent():
    with pytest.raises(SpecError, match="observe.gali: method SABA2C has no tangent map"):
        spec_from_dict(small_spec(**{"observe.gali": {}}))
    with pytest.raises(SpecError, match="observe.gali: the tangent map of the dashpots"):
        _gali_spec(**{"dissipation": {"kind": "dashpot", "gamma": 0.1}})


def _run_spec(**over):
    base = {"chain.N": 60, "excitation.amplitude": 5.0, "integration.dt": 0.05,
            "integration.t_max": 60.0, "output.points_per_decade": 5,
            "observe.gali": {"orders": [2, 4]}, "observe.lyapunov": {"initial": "random"}}
    base.update(over)
    return _gali_spec(**base)


def test_window_on_and_off_bit_identical():
    a = run_realization(_run_spec(**{"integration.window": True}), 0)
    b = run_realization(_run_spec(**{"integration.window": False}), 0)
    for name in ("gali", "sali", "lyapunov_spectrum", "lyapunov", "m2"):
        assert np.array_equal(a[name], b[name], equal_nan=True), name


def test_run_rows_are_consistent():
    """In a run: at the first sample (t = dt) GALI is still 1 and SALI sqrt 2 (orthonormal
    w(0)), to O(dt); SALI = GALI_2 sqrt(2 / (1 + |cos|)) lies in [GALI_2, sqrt 2 GALI_2];
    GALI_4 <= GALI_2 (a volume of more unit vectors is no larger)."""
    r = run_realization(_run_spec(), 0)
    g, s = r["gali"], r["sali"]
    assert g[0] == pytest.approx([1.0, 1.0], abs=1e-3) and s[0] == pytest.approx(math.sqrt(2), abs=1e-2)
    assert np.all(s >= g[:, 0] * (1 - 1e-12)) and np.all(s <= math.sqrt(2) * g[:, 0] * (1 + 1e-12))
    assert np.all(g[:, 1] <= g[:, 0] * (1 + 1e-12))
    assert np.isfinite(r["lyapunov_spectrum"]).all() and r["lyapunov_spectrum"].shape[1] == 4


def test_orbit_and_lyapunov_of_a_run_without_gali_are_unchanged_by_the_rows():
    """A run with observe.lyapunov alone follows its one vector exactly as before (no extra
    calls); with observe.gali beside it the orbit is the same to round-off (the set's checks
    split the calls)."""
    spec = _run_spec()
    spec.observe.gali = None
    a = run_realization(spec, 0)
    b = run_realization(_run_spec(), 0)
    assert np.allclose(a["m2"], b["m2"], rtol=1e-9)
    assert np.allclose(a["lyapunov"][1:], b["lyapunov"][1:], rtol=1e-6)


def test_the_gap_watch_keeps_its_clock_through_the_sets_split_calls():
    """The set's checks split each advance into calls at multiples of check_time (200 steps
    here); the gap watch numbers every call's steps from the run's start, so the contacts'
    first openings (an orbit's property, to round-off: within one step) are those of a run
    without the set.  Hertz without precompression: gaps open as the pulse passes, the far
    ones late, inside advances of several hundred steps (log-spaced samples)."""
    over = {"chain.precompression": False, "excitation.amplitude": 1.0, "chain.N": 200,
            "integration.t_max": 150.0, "observe.gaps": {"half_width": 100, "interval": 50.0}}
    spec = _run_spec(**over)
    spec.observe.gali = None
    alone = run_realization(spec, 0)["gap_first_open_time"]
    with_set = run_realization(_run_spec(**over), 0)["gap_first_open_time"]
    assert np.isfinite(alone).sum() >= 50 and np.nanmax(alone) > 100  # many, late too
    assert np.array_equal(np.isnan(alone), np.isnan(with_set))
    assert np.nanmax(np.abs(alone - with_set)) <= 0.05 + 1e-12  # one step, dt = 0.05


def test_stop_and_resume_bit_identical():
    """A realization stopped mid-way and resumed from its saved state (which carries the
    vectors, the accumulated ln R_ii, C and ln |C_ii|) gives the same numbers to the last bit."""
    from granular_cli.realization import StopRequested

    spec = _run_spec(**{"integration.t_max": 100.0})
    whole = run_realization(spec, 1)

    r = StopAt(12)  # stops at its 12th look, saving; then resumes from that state
    with pytest.raises(StopRequested):
        run_realization(spec, 1, resumable=r)
    assert int(r.state["_step"]) > 0 and "_gali_c" in r.state and "_du" in r.state
    resumed = run_realization(spec, 1, resumable=r)
    for key in ("gali", "sali", "lyapunov_spectrum", "lyapunov", "m2"):
        assert np.array_equal(resumed[key], whole[key], equal_nan=True), key


# -- the analysis, by hand ---------------------------------------------------------------------

def test_reduce_gali_by_hand():
    """Three realizations, t = 10^(j/10) = 1 .. 1e4: GALI_2 = 1 (regular), 10^(-t/100) (below
    1e-8 from the first sample past t = 800, t = 1000) and 1 then 0 from t = 10^0.5 (below the
    smallest double: at the floor, -300).  The mean of log10, the first times, the fraction by
    t, and the median first time of (10^0.5, 1000, never) with never counted as the latest:
    1000."""
    import xarray as xr

    from granular_cli.analysis import AnalysisParams, Reduction
    from granular_cli.analysis.gali import (GALI_THRESHOLD, LOG10_GALI_FLOOR, reduce_gali)

    assert GALI_THRESHOLD == 1e-8 and LOG10_GALI_FLOOR == -300.0
    from granular_cli.analysis.gali import log10_clamped

    got = log10_clamped(np.array([1e-310, 0.0, 1e-300, 1e-5, 1.0, np.nan]))  # a subnormal too
    assert np.array_equal(got, [-300.0, -300.0, -300.0, -5.0, 0.0, np.nan], equal_nan=True)
    t = 10 ** (np.arange(41) / 10)
    g2 = np.stack([np.ones(t.size), 10 ** (-t / 100), np.zeros(t.size)])
    g2[2, :5] = 1.0  # the third aligns at t = 10^0.5
    G = np.stack([g2, g2 ** 2], axis=2)  # orders 2 and 4 (here GALI_4 = GALI_2^2)
    ds = xr.Dataset({"gali": (("realization", "time", "gali_order"), G),
                     "sali": (("realization", "time"), g2),
                     "lyapunov_spectrum": (("realization", "time", "index"),
                                           np.full((3, t.size, 4), 0.5))},
                    coords={"time": t, "realization": [0, 1, 2], "gali_order": [2, 4],
                            "index": [1, 2, 3, 4]})
    ctx = Reduction(ds, AnalysisParams(n_bootstrap=0), "hand", 10, 100, t, 3)
    out, coords, attrs = reduce_gali(ctx)
    want = (0.0 + (-t / 100) + np.where(np.arange(t.size) < 5, 0.0, -300.0)) / 3
    assert out["log10_gali_mean"][1][:, 0] == pytest.approx(want, rel=1e-12)
    first = t[np.flatnonzero(10 ** (-t / 100) < 1e-8)[0]]  # t = 1000 (10^(-10) < 1e-8)
    times = out["gali_chaos_time"][1]
    assert np.isnan(times[0, 0]) and times[1, 0] == first and times[2, 0] == t[5]
    # GALI_4 = GALI_2^2 < 1e-8 once GALI_2 < 1e-4: at t > 400
    assert times[1, 1] == t[np.flatnonzero(t > 400)[0]]
    frac = out["gali_chaotic_fraction"][1][:, 0]
    assert frac[4] == 0 and frac[5] == pytest.approx(1 / 3) and frac[-1] == pytest.approx(2 / 3)
    assert attrs["gali_chaotic_fraction_last"] == pytest.approx(2 / 3)
    assert attrs["gali_chaos_time_median"] == first  # of (t[5], 1000, never)
    assert attrs["gali_criterion_order"] == 2
    assert attrs["lyapunov_spectrum_last"] == pytest.approx([0.5] * 4)


def test_the_summary_has_a_line_for_each_order_asked():
    """analyze's GALI block: one line per order at t_max, from the analysis' variables.  Three
    realizations, orders 2 and 8: GALI_2 fell below the threshold at t = 50 and 100 in two of
    them, GALI_8 at t = 10 and 30 (the third never: the latest), so the fraction is 2/3 for
    both and the median first times are 100 and 30; <log10 GALI_m> at t_max -3 and -5."""
    import xarray as xr

    from granular_cli.analysis import format_summary, summary_row

    t = np.array([1.0, 10.0, 100.0])
    a = xr.Dataset({"participation_star": ((), 3.0),
                    "gali_chaotic_fraction": (("time", "gali_order"),
                                              [[0, 0], [0, 1 / 3], [2 / 3, 2 / 3]]),
                    "log10_gali_mean": (("time", "gali_order"), [[0, 0], [-1, -2], [-3, -5]]),
                    "gali_chaos_time": (("realization", "gali_order"),
                                        [[50.0, 10.0], [100.0, 30.0], [np.nan, np.nan]])},
                   coords={"time": t, "gali_order": [2, 8], "realization": [0, 1, 2]},
                   attrs={"source_run": "r/run.nc", "label": "x",
                          "lyapunov_spectrum_last": [0.07, 0.06]})
    text = format_summary([summary_row(a)]).splitlines()
    head = next(i for i, ln in enumerate(text) if "GALI_m<thr" in ln)  # the GALI block's
    lines = [ln.split() for ln in text[head + 2:head + 4]]  # below its header and rule
    assert lines == [["run.nc", "x", "2", "-3.00", "0.67", "100", "7.00e-02"],
                     ["run.nc", "x", "8", "-5.00", "0.67", "30", "7.00e-02"]]


def test_one_long_call_resolves_gali_below_round_off():
    """One advance over t = 4000 of the chaotic 4-bead chain: the set is orthonormalized every
    check_time inside it, so GALI_2 comes out near exp(-(sigma_1 - sigma_2) t) ~ 1e-26 rather
    than at the ~1e-16 where two vectors left to align become one in floating point."""
    spec = _gali_spec(**{"chain.N": 4, "excitation.amplitude": 10.0, "integration.dt": 0.02,
                         "observe.gali": {"orders": [2], "initial": "random", "half_width": 4}})
    ch = make_chain(spec, 0)
    u, p = initial_state(spec, ch)
    ts = initial_vectors(spec, ch, 0)
    st = Stepper(ch, "ABA864", 0.02)
    st.follow(ts)
    st.advance(u, p, 200000)
    ts.orthonormalize()
    assert ts.log_gali(2) < math.log(1e-20)


@pytest.mark.parametrize("model", ["hertz", "harmonic", "fput3", "fput4"])
@pytest.mark.parametrize("method", ["ABA2", "SABA2", "ABA864", "YOSHIDA4"])
def test_every_law_and_method_the_set_moves_each_vector_as_one(model, method):
    """Every law and every method with a tangent map: the three vectors of a set, moved
    together by one stiffness computation per kick, are the three vectors each moved alone by
    observe.lyapunov's one-vector path (checked against DOP853 in tests/test_tangent.py): GALI_2,
    GALI_3 and the growth of the first vector from the three lone vectors, by the singular values
    of their unit matrix, agree to 1e-10."""
    spec = _gali_spec(**{"model": model, "chain.N": 20, "excitation.amplitude": 0.5,
                         "integration.method": method, "integration.dt": 0.02,
                         "observe.gali": {"orders": [2, 3], "initial": "random",
                                          "half_width": 3}})
    ch = make_chain(spec, 0)
    u0, p0 = initial_state(spec, ch)
    ts = initial_vectors(spec, ch, 0)
    lone = [Tangent(ts.du[j].copy(), ts.dp[j].copy()) for j in range(3)]
    st = Stepper(ch, method, 0.02)
    st.follow(ts)
    u, p = u0.copy(), p0.copy()
    st.advance(u, p, 2000)
    ts.orthonormalize()
    du = np.zeros((3, ch.N + 2))
    dp = np.zeros((3, ch.N + 2))
    for j, w in enumerate(lone):
        sj = Stepper(ch, method, 0.02)
        sj.follow(w)
        uj, pj = u0.copy(), p0.copy()
        sj.advance(uj, pj, 2000)
        # the same orbit to round-off (the set's calls are split at every check_time)
        assert np.allclose(uj, u, rtol=0, atol=1e-12) and np.allclose(pj, p, rtol=0, atol=1e-12)
        du[j], dp[j] = w.du, w.dp
        if j == 0:
            growth = w.log_norm + math.log(w.norm())
    for m in (2, 3):
        assert math.exp(ts.log_gali(m)) == pytest.approx(_direct(du, dp, m), rel=1e-10)
    assert ts.log_r[0] == pytest.approx(growth, rel=1e-10, abs=1e-12)
    assert _direct(du, dp, 3) < 0.999  # the vectors did turn


def test_the_window_covers_every_vector_of_the_set():
    """Through the Python API a set may hold vectors far apart: w_1 at n0 and w_2 at n0 + 150
    (past the window's first margin, 121 sites for ABA864) — the window must follow the
    support of every vector, not only the first's: window on and off bit-identical."""
    spec = _gali_spec(**{"chain.N": 400, "excitation.amplitude": 1.0})
    ch = make_chain(spec, 0)
    n0 = spec.site
    res = {}
    for window in (True, False):
        u, p = initial_state(spec, ch)
        du, dp = np.zeros((2, ch.N + 2)), np.zeros((2, ch.N + 2))
        du[0, n0], du[1, n0 + 150] = 1.0, 1.0
        ts = TangentSet(du, dp)
        st = Stepper(ch, "ABA864", 0.05, window=window, start=n0)
        st.follow(ts)
        for j in range(40):
            st.advance(u, p, 50, 50 * j)
        ts.orthonormalize()
        res[window] = (ts.du.copy(), ts.log_gali(2), ts.log_r.copy())
    assert np.array_equal(res[True][0], res[False][0])
    assert res[True][1] == res[False][1] and np.array_equal(res[True][2], res[False][2])
