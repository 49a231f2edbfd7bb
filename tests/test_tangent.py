"""Tangent dynamics (docs/CHAOS.md): the tangent map of the splitting, against results that do
not come from granchain's kernels.

- kick_tangent against the central difference of the kick itself, and against hand-computed
  numbers on a three-bead chain;
- the harmonic chain is linear: its tangent dynamics from w(0) = (e_n0, 0) is the orbit of a
  unit displacement of bead n0, to the last bit;
- the tangent vector against the difference of two nearby orbits (delta = 1e-8);
- ln ||w(t)|| against scipy's DOP853 on the variational equations written here in numpy
  (rtol 1e-12), Hertz with F > 0 and F = 0, with the method's convergence order in dt;
- the Lyapunov rows: hand-computed norms, DVD moments and centroids;
- invariance: the same Lambda with n_jobs 1 and 2, window on and off, a stop and resume.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granular_cli import spec_from_dict
from granular_cli.chain import HARMONIC, HERTZ, HERTZ_F0, ChainArrays
from granular_cli.initial import initial_state, make_chain
from granular_cli.observe.lyapunov import initial_tangent
from granular_cli.stepper import Stepper, Tangent
from granular_cli.realization import run_realization
from granular_cli.backends import run_realizations
from granular_cli.forces import Deviation, Scratch, kick, kick_tangent
from granular_cli.spec import SpecError

from conftest import StopAt, paper_chain, small_spec


def _lyap_spec(**over):
    base = {"integration.method": "ABA864", "integration.dt": 0.05, "observe.lyapunov": {"initial": "site"}}
    base.update(over)
    return spec_from_dict(small_spec(**base))


def _log_norm(t: Tangent) -> float:
    return t.log_norm + math.log(t.norm())


def _thirty_beads(prec, kind, amp, half_width):
    """(spec, chain, u, p, w) of realization 0 of a 30-bead chain, random w(0) over n0 +- hw."""
    spec = _lyap_spec(**{"chain.N": 30, "chain.precompression": prec,
                         "excitation.kind": kind, "excitation.amplitude": amp,
                         "observe.lyapunov": {"initial": "random", "half_width": half_width}})
    ch = make_chain(spec, 0)
    u, p = initial_state(spec, ch)
    return spec, ch, u, p, initial_tangent(spec, ch, 0)


# -- the kernel -----------------------------------------------------------------------------

def test_kick_tangent_hand_three_beads():
    """Harmonic, beads 1..3 between walls, K = (K1..K4) = (1, 2, 3, 4), m = 1:
    dp_n += h (K_n (du_{n-1} - du_n) - K_{n+1} (du_n - du_{n+1})), du = (0, 1, -2, 0.5, 0)."""
    n = 5
    K = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    u, p = np.zeros(n), np.zeros(n)
    du = np.array([0.0, 1.0, -2.0, 0.5, 0.0])
    dp = np.array([0.0, 0.1, 0.2, 0.3, 0.0])
    invm = np.ones(n)
    z = np.zeros(n)
    c, k, w = np.zeros(n), np.zeros(n), np.zeros(n)
    kick_tangent(ChainArrays(HARMONIC, invm, z, z, z, K, z, z), 0.5, u, p, Deviation(du, dp),
                 Scratch(c, k, w), 1, 3)
    # bead 1: 1*(0 - 1) - 2*(1 - (-2)) = -7;  bead 2: 2*(1 + 2) - 3*(-2 - 0.5) = 13.5
    # bead 3: 3*(-2 - 0.5) - 4*(0.5 - 0) = -9.5
    assert dp[1:4] == pytest.approx([0.1 - 3.5, 0.2 + 6.75, 0.3 - 4.75], abs=1e-15)
    assert np.all(p == 0) and np.all(u == 0)  # the orbit at rest stays at rest


@pytest.mark.parametrize("model,prec", [(HERTZ, True), (HERTZ_F0, False)])
def test_kick_tangent_is_the_derivative_of_the_kick(model, prec):
    """dp of kick_tangent = (kick(u + e du) - kick(u - e du)) / 2e, also across an open gap
    (k = 0 there) and, for F = 0, at contacts that do not touch."""
    spec = _lyap_spec(**{"chain.N": 12, "chain.precompression": prec})
    ch = make_chain(spec, 0)
    assert ch.kernel.model == model
    rng = np.random.default_rng(4)
    u = np.zeros(14)
    u[1:13] = 0.3 * rng.standard_normal(12)
    u[6], u[7] = 2.0, -2.0  # contact 7 wide open: y < -1 with F > 0, x < 0 with F = 0
    du = np.zeros(14)
    du[1:13] = rng.standard_normal(12)
    h, eps = 0.3, 1e-6
    s = Scratch(*(np.zeros(14) for _ in range(3)))

    def kicked(uu):
        pp = np.zeros(14)
        kick(ch.kernel, h, uu.copy(), pp, s, 1, 12)
        return pp

    fd = (kicked(u + eps * du) - kicked(u - eps * du)) / (2 * eps)
    p, dp = np.zeros(14), np.zeros(14)
    kick_tangent(ch.kernel, h, u.copy(), p, Deviation(du.copy(), dp), s, 1, 12)
    assert np.abs(dp - fd).max() < 1e-7 * max(1.0, np.abs(fd).max())
    assert np.abs(fd).max() > 0.01
    assert np.array_equal(p, kicked(u))  # the orbit's kick is the same


# -- exact: the harmonic chain's tangent dynamics is its own orbit -----------------------------

@pytest.mark.parametrize("method", ["ABA2", "SABA2", "ABA864", "YOSHIDA4"])
def test_harmonic_tangent_is_the_orbit_of_a_unit_displacement(method):
    spec = _lyap_spec(**{"model": "harmonic", "integration.method": method,
                         "chain.N": 120})
    ch = make_chain(spec, 0)
    n0 = spec.site
    u, p = np.zeros(122), np.zeros(122)
    u[n0] = 1.0  # the orbit of a unit displacement
    w = initial_tangent(spec, ch, 0)  # site: du = e_n0
    uo, po = np.zeros(122), np.zeros(122)  # an orbit at rest (the Hessian is constant)
    uo[n0] = 0.3
    a = Stepper(ch, method, 0.1, window=True, start=n0)
    b = Stepper(ch, method, 0.1, window=True, start=n0)
    b.follow(w)
    for n in (1, 7, 50, 200):
        a.advance(u, p, n)
        b.advance(uo, po, n)
        assert np.array_equal(w.du, u) and np.array_equal(w.dp, p)
    assert np.abs(u).max() > 0.05 and np.count_nonzero(u) > 60


# -- the tangent vector is the derivative of the flow -------------------------------------------

@pytest.mark.parametrize("prec,kind,amp", [(True, "displacement", 1.0),
                                           (False, "momentum", 1.0)])
def test_tangent_against_two_nearby_orbits(prec, kind, amp):
    spec, ch, u, p, w = _thirty_beads(prec, kind, amp, 4)
    a = Stepper(ch, "ABA864", 0.02)
    a.follow(w)
    worst = {}
    orbits = {d: (u + d * w.du, p + d * w.dp, Stepper(ch, "ABA864", 0.02))
              for d in (1e-8, 1e-10)}
    for _ in range(5):
        a.advance(u, p, 100)
        tan = np.concatenate([w.du, w.dp])
        for d, (u2, p2, b) in orbits.items():
            b.advance(u2, p2, 100)
            diff = np.concatenate([(u2 - u) / d, (p2 - p) / d])
            worst[d] = max(worst.get(d, 0.0), np.abs(diff - tan).max() / np.abs(tan).max())
    # F > 0 without gaps: smooth forces, the difference is w + O(delta) (measured 1e-8 at
    # delta = 1e-8); F = 0: k ~ sqrt(x) at a contact the two orbits close at slightly
    # different times, so the difference departs from w by more (5e-4 relative at 1e-8) but
    # it still converges to w as delta -> 0
    assert worst[1e-8] < (1e-6 if prec else 2e-3)
    if not prec:  # (with F > 0 rounding, 1e-16 / delta, already dominates at 1e-10)
        assert worst[1e-10] < worst[1e-8] / 3


# -- against DOP853 on the variational equations ------------------------------------------------

class Variational:
    """Eq. 1 and its variational equations in numpy, y = (u, v, du, dv) of beads 1..N:
    m v' = F_n - F_{n+1}, F_c = A_c [d_c + x_c]_+^(3/2); m dv' = dF_n - dF_{n+1},
    dF_c = (3/2) A_c [d_c + x_c]_+^(1/2) (du_{c-1} - du_c)."""

    def __init__(self, radii, alpha, precompression):
        self.A, self.d, self.m = paper_chain(radii, alpha, precompression)
        self.n = self.m.size

    def rhs(self, t, y):
        n = self.n
        u, v, du, dv = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:]
        U = np.concatenate([[0.0], u, [0.0]])
        dU = np.concatenate([[0.0], du, [0.0]])
        o = np.maximum(self.d + U[:-1] - U[1:], 0.0)
        F = self.A * o ** 1.5
        dF = 1.5 * self.A * np.sqrt(o) * (dU[:-1] - dU[1:])
        return np.concatenate([v, (F[:-1] - F[1:]) / self.m, dv, (dF[:-1] - dF[1:]) / self.m])

    def log_norm(self, u0, v0, du0, dv0, t):
        s = solve_ivp(self.rhs, (0.0, t), np.concatenate([u0, v0, du0, dv0]), method="DOP853",
                      rtol=1e-12, atol=1e-14)
        assert s.success
        n = self.n
        du, dv = s.y[2 * n:3 * n, -1], s.y[3 * n:, -1]
        return math.log(math.sqrt(np.sum(du ** 2) + np.sum((self.m * dv) ** 2)))


@pytest.mark.parametrize("prec,kind,amp,smooth", [
    (True, "displacement", 0.3, True), (True, "momentum", 0.3, True),  # no contact opens
    (True, "displacement", 1.0, False),  # a gap opens: k jumps to 0
    (False, "momentum", 1.0, False), (False, "displacement", 1.0, False)])  # k ~ sqrt(x)
def test_log_norm_agrees_with_dop853_variational(prec, kind, amp, smooth):
    """ln ||w(20)|| of ABA864 against DOP853; where the forces are smooth along the orbit the
    error falls 16x per halving of dt (4th order, measured 16.0, 16.1); where a contact opens
    or (F = 0) closes, the stiffness is not smooth there and the order drops (measured ratios
    2.3 - 7.4 per halving), but dt = 0.005 still gives <= 1e-6 relative."""
    T = 20.0
    spec, ch, u0, p0, w0 = _thirty_beads(prec, kind, amp, 5)
    ref = Variational(ch.radii, 2.0, prec)
    inner = slice(1, -1)
    want = ref.log_norm(u0[inner], p0[inner] * ch.invm[inner], w0.du[inner],
                        w0.dp[inner] * ch.invm[inner], T)
    errs = []
    for dt in ((0.08, 0.04, 0.02) if smooth else (0.02, 0.005)):
        u, p = u0.copy(), p0.copy()
        w = Tangent(w0.du.copy(), w0.dp.copy())
        st = Stepper(ch, "ABA864", dt)
        st.follow(w)
        st.advance(u, p, int(round(T / dt)))
        errs.append(abs(_log_norm(w) - want))
    assert abs(want) > 0.5  # w has grown: the comparison means something
    assert errs[-1] <= 1e-6 * abs(want)
    if smooth:
        assert 12 < errs[0] / errs[1] < 20 and 12 < errs[1] / errs[2] < 20
    else:
        assert errs[0] / errs[1] > 4  # at least first order over a factor 4 in dt


# -- the rows, by hand ----------------------------------------------------------------------------

def test_tangent_renormalize_by_hand():
    du, dp = np.zeros(5), np.zeros(5)
    du[2], dp[3] = 3.0, 4.0  # ||w|| = 5
    w = Tangent(du, dp, log_norm=1.0)
    assert w.renormalize() == pytest.approx(1.0 + math.log(5.0), abs=1e-15)
    assert w.du[2] == pytest.approx(0.6) and w.dp[3] == pytest.approx(0.8)
    w.du *= 1e120  # out of the safe range: divided out, nothing lost
    w.dp *= 1e120
    w.keep_safe()
    assert w.norm() == pytest.approx(1.0)
    assert w.log_norm == pytest.approx(1.0 + math.log(5.0) + 120 * math.log(10.0), rel=1e-14)
    w.du *= 1e50  # inside the safe range: left alone
    w.keep_safe()
    assert w.norm() == pytest.approx(0.6e50)


def test_lyapunov_rows_by_hand(monkeypatch):
    """A stepper that does nothing to the orbit but multiplies w by e^(t) between samples and
    sets it to a hand-made vector: Lambda = ln ||w|| / t = 1 + ln 5 / t ... and the DVD
    moments of du = 3 at n0 + 2, dp = 4 at n0 - 1 (xi = 0.36, 0.64)."""
    import granular_cli.stepper as ens

    spec = _lyap_spec(**{"chain.N": 40, "integration.dt": 1.0, "integration.t_max": 10.0,
                         "excitation.kind": "momentum",
                         "output.points_per_decade": 1, "observe.dvd": {"times": [10.0]}})
    n0 = spec.site

    def jobs(self, u, p, n_steps, step0=0):  # the advances the driver makes: none for the engine
        w = self.tangent
        w.du[:], w.dp[:] = 0.0, 0.0
        w.du[n0 + 2], w.dp[n0 - 1] = 3.0 * math.exp(n_steps), 4.0 * math.exp(n_steps)
        return iter(())

    monkeypatch.setattr(ens.Stepper, "jobs", jobs)
    r = run_realization(spec, 0)
    # samples at t = 1 and 10 (steps 1, 10): ln ||w|| accumulates (ln 5 + 1) + (ln 5 + 9)
    assert r["lyapunov"] == pytest.approx([1 + math.log(5), (10 + 2 * math.log(5)) / 10],
                                          rel=1e-14)
    # xi = 0.36 at +2, 0.64 at -1: m2 = 0.36*4 + 0.64*1, P = 1/(0.36^2 + 0.64^2), centroid
    assert r["dvd_m2"] == pytest.approx([2.08, 2.08], rel=1e-14)
    assert r["dvd_participation"] == pytest.approx([1 / (0.1296 + 0.4096)] * 2, rel=1e-14)
    assert r["dvd_centroid"] == pytest.approx([0.72 - 0.64] * 2, rel=1e-12)
    xi = r["dvd"][0]
    assert xi[n0 + 2] == pytest.approx(0.36) and xi[n0 - 1] == pytest.approx(0.64)
    assert xi.sum() == pytest.approx(1.0)
    # the orbit did not move: the kick's energy sits at n0 (centroid 0, front at n0)
    assert np.all(r["energy_centroid"] == 0.0)
    assert list(r["dvd_energy_front"][0]) == [0, 0]


def test_random_initial_vector_is_unit_and_local():
    spec = _lyap_spec(**{"observe.lyapunov": {"initial": "random", "half_width": 3}})
    ch = make_chain(spec, 1)
    w = initial_tangent(spec, ch, 1)
    n0 = spec.site
    assert w.norm() == pytest.approx(1.0, abs=1e-15)
    nz = np.flatnonzero(w.du)
    assert nz.min() == n0 - 3 and nz.max() == n0 + 3 and np.count_nonzero(w.dp) == 7
    assert not np.array_equal(w.du, initial_tangent(spec, ch, 2).du)  # per realization
    assert np.array_equal(w.du, initial_tangent(spec, ch, 1).du)  # reproducible


def test_spec_refuses_what_has_no_tangent():
    with pytest.raises(SpecError, match="SABA2C has no tangent map.*allowed: SABA2, ABA2"):
        spec_from_dict(small_spec(**{"observe.lyapunov": {}}))  # small_spec: SABA2C
    with pytest.raises(SpecError, match="observe.dvd needs observe.lyapunov"):
        spec_from_dict(small_spec(**{"integration.method": "ABA864",
                                     "observe.dvd": {"times": [1.0]}}))


def test_stepper_refuses_to_follow_a_vector_with_a_corrector():
    """The Python API's layer below the spec: Stepper.follow with SABA2C (a corrector)."""
    spec = _lyap_spec(**{"model": "harmonic", "chain.N": 40})
    ch = make_chain(spec, 0)
    w = initial_tangent(spec, ch, 0)
    with pytest.raises(ValueError, match="SABA2C has no tangent map"):
        Stepper(ch, "SABA2C", 0.1).follow(w)


def test_kernel_refuses_a_corrector_stage_with_a_vector():
    """The kernel's own guard (integrators._stage), below Stepper.follow: a deviation vector
    handed to a SABA2C stepper behind follow's back stops at the first corrector stage instead
    of being carried by a wrong (identity) tangent map."""
    spec = _lyap_spec(**{"model": "harmonic", "chain.N": 40})
    ch = make_chain(spec, 0)
    st = Stepper(ch, "SABA2C", 0.1)
    st.tangent = initial_tangent(spec, ch, 0)  # what follow would refuse
    u, p = initial_state(spec, ch)
    with pytest.raises(ValueError, match="the corrector has no tangent map"):
        st.advance(u, p, 1)


# -- physics and invariance ------------------------------------------------------------------------

def test_harmonic_chain_is_regular_slope_minus_one():
    """The disordered harmonic chain is linear and its normal modes are bounded: ||w|| stays
    bounded, Lambda ~ 1/t, the slope of <log10 Lambda> tends to -1.  (A random w(0): from
    du = e_n0 alone ||w|| stays below ||w(0)|| here, Lambda < 0, and log10 Lambda is
    undefined; the analysis then has no slope.)"""
    from granular_cli.analysis import AnalysisParams, analyze
    from granular_cli.store import build_dataset

    spec = _lyap_spec(**{"model": "harmonic", "chain.N": 100, "integration.dt": 0.2,
                         "integration.t_max": 2e4, "ensemble.realizations": 8,
                         "output.points_per_decade": 20,
                         "observe.lyapunov": {"initial": "random", "half_width": 10}})
    res = run_realizations(spec, n_jobs=1, progress=False)
    a = analyze(build_dataset(spec, res), AnalysisParams(n_bootstrap=0))
    t, y = a["time"].values, a["log10_lyapunov_mean"].values
    late = t >= 1e3  # ln ||w|| is bounded but oscillates: the OLS slope over 1.3 decades
    assert np.polyfit(np.log10(t[late]), y[late], 1)[0] == pytest.approx(-1.0, abs=0.1)
    assert a.attrs["lyapunov_slope_centered"] == pytest.approx(-1.0, abs=0.25)
    assert a.attrs["chaotic_fraction_last"] == 0.0


def test_lyapunov_invariant_under_jobs_window_and_resume():
    # a random w(0) over n0 +- 140, wider than the window's first margin (121 sites for ABA864):
    # the window must cover the deviation vector, not only the orbit
    spec = _lyap_spec(**{"chain.N": 300, "integration.t_max": 200.0, "ensemble.realizations": 2,
                         "observe.lyapunov": {"initial": "random", "half_width": 140},
                         "observe.dvd": {"times": [50.0, 200.0]}})
    one = run_realizations(spec, n_jobs=1, progress=False)
    two = run_realizations(spec, n_jobs=2, progress=False)
    nowin = run_realizations(spec.model_copy(update={"integration": spec.integration.model_copy(
        update={"window": False})}), n_jobs=1, progress=False)
    for i in range(2):
        for key in ("lyapunov", "dvd", "dvd_m2", "m2"):
            assert np.array_equal(one[i][key], two[i][key], equal_nan=True)
            assert np.array_equal(one[i][key], nowin[i][key], equal_nan=True)

    from granular_cli.realization import StopRequested

    r = StopAt(30)  # stops at its 30th look, saving; then resumes from that state
    with pytest.raises(StopRequested):
        run_realization(spec, 1, resumable=r)
    assert int(r.state["_step"]) > 0 and "_du" in r.state
    resumed = run_realization(spec, 1, resumable=r)
    for key in ("lyapunov", "dvd", "dvd_participation"):
        assert np.array_equal(resumed[key], one[1][key], equal_nan=True)


# -- the analysis, by hand ---------------------------------------------------------------------

def test_decade_slopes_and_onset_by_hand():
    from granular_cli.analysis import chaos_onset, decade_slopes

    t = 10 ** (np.arange(31) / 10)  # 1 .. 1000, 10 per decade
    lx = np.log10(t)
    rows = np.stack([-lx, np.full(t.size, 2.0), -0.3 * lx + 1.0])
    s = decade_slopes(t, rows)
    assert np.all(np.isnan(s[:, :10]))  # the decade before t reaches before t = 1
    assert s[0, 10:] == pytest.approx(-1.0, abs=1e-12)
    assert s[1, 10:] == pytest.approx(0.0, abs=1e-12)
    assert s[2, 10:] == pytest.approx(-0.3, abs=1e-12)
    rows[2, 15] = np.nan  # a missing value: no slope wherever its decade covers it
    s = decade_slopes(t, rows)
    assert np.all(np.isnan(s[2, 15:26])) and np.isfinite(s[2, 26])
    from granular_cli.analysis import decade_judged
    assert decade_judged(t).tolist() == [False] * 10 + [True] * 21

    tt = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    judged = np.array([False, True, True, True, True, True])
    ch = np.array([[True, False, True, True, True, True],   # from t = 3
                   [True, True, True, False, True, True],   # from t = 5
                   [True, True, True, True, True, False],   # not at the end: NaN
                   [False, True, True, True, True, True]])  # from t = 2 (t = 1 not judged)
    on = chaos_onset(tt, ch, judged)
    assert on[:2].tolist() == [3.0, 5.0] and np.isnan(on[2]) and on[3] == 2.0


def test_reduce_lyapunov_by_hand():
    """Two regular realizations (Lambda = 2/t) and one chaotic (Lambda = 0.01): slopes -1 and
    0, chaotic fraction 1/3; DVD centroid 3, energy centroid -1, m2 16: distance 4, relative 1."""
    import xarray as xr

    from granular_cli.analysis import AnalysisParams, Reduction, reduce_lyapunov

    t = 10 ** (np.arange(41) / 10)  # 1 .. 1e4
    L = np.stack([2.0 / t, 2.0 / t, np.full(t.size, 0.01)])
    L[0, 30] = -1e-5  # ||w|| below ||w(0)|| at t = 1000: not chaotic, and still judged
    one = np.ones_like(L)
    d = ("realization", "time")
    ds = xr.Dataset({"lyapunov": (d, L), "dvd_m2": (d, 100.0 * one),
                     "dvd_participation": (d, 7.0 * one), "dvd_centroid": (d, 3.0 * one),
                     "energy_centroid": (d, -1.0 * one), "m2": (d, 16.0 * one),
                     "participation": (d, 5.0 * one)},
                    coords={"time": t, "realization": [0, 1, 2]})
    ctx = Reduction(ds, AnalysisParams(n_bootstrap=0), "hand", 10, 100, t, 3)
    out, coords, attrs = reduce_lyapunov(ctx)
    mean = (2 * np.log10(2.0 / t) + np.log10(0.01)) / 3
    # the mean and the slope start after the last time some realization has Lambda <= 0
    assert np.all(np.isnan(out["log10_lyapunov_mean"][1][:31]))
    assert out["log10_lyapunov_mean"][1][31:] == pytest.approx(mean[31:], rel=1e-12)
    # <log10 Lambda> = const - (2/3) log10 t: its slope is -2/3 everywhere
    assert out["lyapunov_slope"][1] == pytest.approx(-2.0 / 3.0, abs=1e-6)
    frac = out["chaotic_fraction"][1]
    assert np.all(np.isnan(frac[:10])) and frac[10:] == pytest.approx(1.0 / 3.0)
    assert attrs["chaotic_fraction_last"] == pytest.approx(1.0 / 3.0)
    onset = out["chaos_onset_time"][1]
    assert np.isnan(onset[0]) and np.isnan(onset[1]) and onset[2] == pytest.approx(10.0)
    assert out["log10_dvd_m2_mean"][1] == pytest.approx(2.0)
    assert out["dvd_energy_distance_mean"][1] == pytest.approx(4.0)
    assert out["dvd_energy_distance_relative"][1] == pytest.approx(1.0)
    assert attrs["dvd_participation_last"] == 7.0 and attrs["participation_last"] == 5.0
    assert attrs["lyapunov_last"] == pytest.approx(10 ** mean[-1])


def test_the_default_initial_vector_is_the_one_the_docs_recommend():
    """docs/CHAOS.md recommends a random w(0) (a single-site vector needs a transient to turn
    into the most unstable direction): that is what observe.lyapunov gives without initial."""
    spec = spec_from_dict(small_spec(**{"integration.method": "ABA864",
                                        "observe.lyapunov": {}}))
    assert spec.observe.lyapunov.initial == "random"
