"""The FPUT chains (docs/MODEL.md §7): the Hertz force expanded about the precompression.

Derivation (normalized units, docs/MODEL.md §2; y = x / delta', x = u_{n-1} - u_n):

    A'(delta' + x)^(3/2) = A' delta'^(3/2) (1 + y)^(3/2),
    (1 + y)^(3/2) = 1 + (3/2) y + (3/8) y^2 - (1/16) y^3 + (3/128) y^4 - ...

(binomial series: C(3/2, 2) = (3/2)(1/2)/2 = 3/8, C(3/2, 3) = (3/2)(1/2)(-1/2)/6 = -1/16,
C(3/2, 4) = (3/2)(1/2)(-1/2)(-3/2)/24 = 3/128), so with y^k = x^k delta'^(-k)

    K2 = (3/2) A' delta'^(1/2)  (= K'),   K3 = (3/8) A' delta'^(-1/2) = K2 / (4 delta'),
    K4 = -(1/16) A' delta'^(-3/2) = -K2 / (24 delta'^2),   K5 = (3/128) A' delta'^(-5/2),

the static A' delta'^(3/2) = 1/6 cancels between a bead's two contacts, fput3's force is
K2 x + K3 x^2, fput4's K2 x + K3 x^2 + K4 x^3; their potentials (dV/dx = force, V(0) = 0)
K2 x^2/2 + K3 x^3/3 (+ K4 x^4/4), their stiffnesses K2 + 2 K3 x (+ 3 K4 x^2).  The first term
fput4 leaves out is K5 x^4, fput3's K4 x^3: the force errors against Hertz.

Every expected number below is computed here from these formulas (fractions for the
homogeneous chain: A' = 1/6, delta' = 1, K2 = 1/4, K3 = 1/16, K4 = -1/96), or by scipy's DOP853
on equations of motion written here in numpy.
"""

import math
from fractions import Fraction as Fr

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granular_cli import Stepper, run_realization, spec_from_dict
from granular_cli.chain import FPUT3, FPUT4, HARMONIC, HERTZ, build_chain, draw_radii, model_code
from granular_cli.forces import _contact_forces, _contact_forces_stiffness, contact_energy
from granular_cli.initial import initial_state, make_chain
from granular_cli.measures import energies, gap_open, total_energy
from granular_cli.observe import make_schedule
from granular_cli.observe.lyapunov import initial_tangent
from granular_cli.spec import SpecError
from granular_cli.stability import _stiffnesses, dt_limit, omega_max_bounds
from granular_cli.stepper import Tangent
from granular_cli.timestep import check_time_step

from conftest import small_spec

MODELS = {"fput3": FPUT3, "fput4": FPUT4}


def law(code, x, A, delta, K, K3, K4):
    """(force, stiffness, energy) of one contact by the kernels the integrator and the
    observers run: the loop kernels on a two-bead view (contact 1, x = u_0 - u_1)."""
    u = np.array([x, 0.0])
    arr = [np.array([0.0, v]) for v in (A, 1.0 / delta, K, K3, K4)]
    c, k, c2 = np.zeros(2), np.zeros(2), np.zeros(2)
    _contact_forces_stiffness(code, u, *arr, c, k)
    _contact_forces(code, u, *arr, c2)
    assert c2[1] == c[1]  # the kick's loop and the corrector's loop agree exactly
    return c[1], k[1], contact_energy(code, x, A, delta, 1.0 / delta, K, K3, K4)


def hand(model, x):
    """Force, stiffness, energy of the homogeneous contact as fractions."""
    x = Fr(x)
    K2, K3, K4 = Fr(1, 4), Fr(1, 16), Fr(-1, 96) if model == "fput4" else Fr(0)
    return (K2 * x + K3 * x**2 + K4 * x**3, K2 + 2 * K3 * x + 3 * K4 * x**2,
            K2 * x**2 / 2 + K3 * x**3 / 3 + K4 * x**4 / 4)


def _spec(model, **over):
    return spec_from_dict(small_spec(**{"model": model, **over}))


# -- the coefficients and the laws ------------------------------------------------------------

def test_coefficients_are_the_taylor_coefficients_of_the_hertz_force():
    for model, code in MODELS.items():
        ch = make_chain(_spec(model), 0)
        hz = make_chain(_spec("hertz"), 0)
        assert ch.model == code == model_code(model, True)
        A, d = hz.A[1:], hz.delta[1:]
        # the linear chain is the Hertz chain's (the same spectrum): equal arrays
        for name in ("A", "delta", "invdelta", "K", "invm"):
            np.testing.assert_array_equal(getattr(ch, name), getattr(hz, name), err_msg=name)
        np.testing.assert_allclose(ch.K[1:], 1.5 * A * d ** 0.5, rtol=1e-14)
        np.testing.assert_allclose(ch.K3[1:], 3 / 8 * A * d ** -0.5, rtol=1e-14)
        np.testing.assert_allclose(ch.K4[1:], -1 / 16 * A * d ** -1.5, rtol=1e-14)
    ho = build_chain(np.ones(5), 1.0, FPUT4)
    np.testing.assert_allclose(ho.K3[1:], 1 / 16, rtol=1e-15)
    np.testing.assert_allclose(ho.K4[1:], -1 / 96, rtol=1e-15)


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("x", [0.5, -0.75, 1.5, -2.0, 1e-9])
def test_force_stiffness_energy_by_hand_homogeneous(model, x):
    # e.g. fput4 at x = 0.5: force 1/8 + 1/64 - 1/768, stiffness 1/4 + 1/16 - 1/128,
    # energy 1/32 + 1/384 - 1/6144
    f, k, v = law(MODELS[model], x, 1 / 6, 1.0, 0.25, 1 / 16, -1 / 96)
    hf, hk, hv = hand(model, x)
    assert f == pytest.approx(float(hf), rel=1e-15)
    assert k == pytest.approx(float(hk), rel=1e-15)
    assert v == pytest.approx(float(hv), rel=1e-15)


@pytest.mark.parametrize("model", list(MODELS))
def test_laws_of_a_disordered_chain_and_their_derivatives(model):
    """Every contact of a disordered chain: the force, stiffness and energy against the
    polynomials with the coefficients from A' and delta'; force = dV/dx, k = dF/dx."""
    ch = make_chain(_spec(model, **{"chain.N": 8}), 0)
    for n in (1, 4, 9):
        A, d = ch.A[n], ch.delta[n]
        K2, K3, K4 = 1.5 * A * d ** 0.5, 3 / 8 * A * d ** -0.5, -1 / 16 * A * d ** -1.5
        if model == "fput3":
            K4 = 0.0
        for x in (-1.3 * d, -0.2 * d, 0.3 * d, 2.5 * d):
            f, k, v = law(ch.model, x, A, d, ch.K[n], ch.K3[n], ch.K4[n])
            assert f == pytest.approx(K2 * x + K3 * x**2 + K4 * x**3, rel=1e-13)
            assert k == pytest.approx(K2 + 2 * K3 * x + 3 * K4 * x**2, rel=1e-13)
            assert v == pytest.approx(K2 * x**2 / 2 + K3 * x**3 / 3 + K4 * x**4 / 4, rel=1e-13)
            h = 1e-6
            fp, _, vp = law(ch.model, x + h, A, d, ch.K[n], ch.K3[n], ch.K4[n])
            fm, _, vm = law(ch.model, x - h, A, d, ch.K[n], ch.K3[n], ch.K4[n])
            assert (vp - vm) / (2 * h) == pytest.approx(f, rel=1e-8)
            assert (fp - fm) / (2 * h) == pytest.approx(k, rel=1e-8)


@pytest.mark.parametrize("model", list(MODELS))
def test_exact_rest_and_no_gap(model):
    """x = 0: force and energy exactly 0, stiffness exactly K2; a stretched contact past the
    static overlap (delta' + x < 0, a gap for Hertz) still pulls the beads together."""
    d = 0.8
    A, K = 1 / (6 * d ** 1.5), 1.5 / (6 * d ** 1.5) * d ** 0.5
    K3, K4 = K / (4 * d), -K / (24 * d * d)
    f, k, v = law(MODELS[model], 0.0, A, d, K, K3, K4)
    assert f == 0.0 and v == 0.0 and k == K
    f, k, v = law(MODELS[model], -1.2 * d, A, d, K, K3, K4)
    assert f < -0.5 * K * d and k > 0.2 * K  # Hertz: f = -1/6 and k = 0 there
    hz, khz, _ = law(HERTZ, -1.2 * d, A, d, K, K3, K4)
    assert hz == pytest.approx(-1 / 6, rel=1e-15) and khz == 0.0


# -- the weakly nonlinear limit: FPUT -> Hertz ---------------------------------------------------

@pytest.mark.parametrize("model,order", [("fput4", 4), ("fput3", 3)])
def test_force_error_against_hertz_falls_as_the_first_omitted_term(model, order):
    """c_fput(x) - c_hertz(x) = -K5 x^4 + ... (fput4), -K4 x^3 + ... (fput3): the measured
    order on a log grid of amplitudes, and the limit of the error over x^order."""
    d = 0.8
    A, K = 1 / (6 * d ** 1.5), 1.5 / (6 * d ** 1.5) * d ** 0.5
    K3, K4 = K / (4 * d), -K / (24 * d * d)
    lead = 3 / 128 * A * d ** -2.5 if order == 4 else K4  # the first omitted coefficient
    for sign in (1.0, -1.0):
        xs = sign * d * np.logspace(-2, -3.5, 4)  # smaller: rounding (~4e-16 of c) shows
        err = np.array([law(MODELS[model], x, A, d, K, K3, K4)[0] - law(HERTZ, x, A, d, K, K3,
                                                                             K4)[0] for x in xs])
        slopes = np.diff(np.log(np.abs(err))) / np.diff(np.log(np.abs(xs)))
        assert np.all(np.abs(slopes - order) < 0.02), slopes
        assert -err[-1] / xs[-1] ** order == pytest.approx(lead, rel=2e-3)


@pytest.mark.parametrize("model,order", [("fput4", 4), ("fput3", 3)])
def test_trajectory_difference_from_hertz_falls_with_the_derived_order(model, order):
    """With u = eps w the Hertz equations in w read m w'' = K2 x + eps K3 x^2 + eps^2 K4 x^3 +
    eps^3 K5 x^4 + ...; fput4 drops the eps^3 term, fput3 the eps^2 one, so w differs by
    O(eps^3) (O(eps^2)) over a fixed time and u by O(eps^4) (O(eps^3)).  The same method and
    dt for both: the discrete maps obey the same expansion.  N = 40, kick at bead 20, t = 20."""
    radii = draw_radii(40, 2.0, 5, 0)
    diffs, eps = [], np.array([0.04, 0.02, 0.01, 0.005])
    for e in eps:
        u = {}
        for code in (HERTZ, MODELS[model]):
            ch = build_chain(radii, 2.0, code)
            uu, pp = np.zeros(42), np.zeros(42)
            pp[20] = e / ch.invm[20]
            Stepper(ch, "SABA2C", 0.02).advance(uu, pp, 1000)
            u[code] = uu
        diffs.append(np.abs(u[HERTZ] - u[MODELS[model]]).max())
    slopes = np.diff(np.log(diffs)) / np.diff(np.log(eps))
    assert np.all(np.abs(slopes - order) < 0.1), slopes


# -- an independent reference: DOP853 on the FPUT equations --------------------------------------

class Reference:
    """The FPUT chain in numpy, y = (u_1..u_N, v_1..v_N): m_n v_n' = F_n - F_{n+1},
    F_c = K2 x + K3 x^2 (+ K4 x^3), x_c = u_{c-1} - u_c, walls u = 0; the coefficients from the
    normalization of docs/MODEL.md §2 and the derivation above."""

    def __init__(self, radii, alpha, quartic):
        r = np.asarray(radii) / ((alpha + 1.0) / 2.0)
        a = np.sqrt(2.0 * r[:-1] * r[1:] / (r[:-1] + r[1:]))  # contacts 1..N+1
        A, d = a / 6.0, a ** (-2.0 / 3.0)
        self.K2, self.K3 = 1.5 * A * np.sqrt(d), 0.375 * A / np.sqrt(d)
        self.K4 = -A / (16.0 * d ** 1.5) if quartic else np.zeros(a.size)
        self.m = r[1:-1] ** 3

    def x(self, u):
        U = np.concatenate([[0.0], u, [0.0]])
        return U[:-1] - U[1:]

    def rhs(self, t, y):
        n = self.m.size
        x = self.x(y[:n])
        F = self.K2 * x + self.K3 * x**2 + self.K4 * x**3
        return np.concatenate([y[n:], (F[:-1] - F[1:]) / self.m])

    def V(self, u):
        x = self.x(u)
        return self.K2 * x**2 / 2 + self.K3 * x**3 / 3 + self.K4 * x**4 / 4

    def E(self, u, v):
        """Eq. 3: m v^2 / 2 + (V_n + V_{n+1}) / 2, beads 1..N."""
        V = self.V(u)
        return 0.5 * self.m * v * v + 0.5 * (V[:-1] + V[1:])


@pytest.mark.parametrize("model,kind,amp,site", [("fput3", "momentum", 1.0, 13),
                                                 ("fput4", "displacement", 1.2, 24),
                                                 ("fput4", "momentum", -0.8, 20)])
def test_granchain_agrees_with_dop853_on_the_fput_equations(model, kind, amp, site):
    N, T, dt, tol = 40, 30.0, 0.005, 1e-7
    spec = _spec(model, **{"chain.N": N, "excitation.kind": kind, "excitation.amplitude": amp,
                           "excitation.site": site, "ensemble.realizations": 1,
                           "integration.dt": dt, "integration.t_max": T,
                           "output.points_per_decade": 5,
                           "observe": {"profiles": {"times": [2.0, 11.0, T]}}})
    res = run_realization(spec, 0)
    ref = Reference(res["radii"], 2.0, model == "fput4")
    u0, v0 = np.zeros(N), np.zeros(N)
    (u0 if kind == "displacement" else v0)[site - 1] = amp
    H0 = float(np.sum(0.5 * ref.m * v0**2) + np.sum(ref.V(u0)))
    samples_t = make_schedule(spec).samples * dt
    times = np.unique(np.r_[samples_t, 2.0, 11.0, T])
    s = solve_ivp(ref.rhs, (0.0, T), np.r_[u0, v0], method="DOP853", rtol=1e-12, atol=1e-14,
                  t_eval=times)
    assert s.success
    at = {round(t / dt): j for j, t in enumerate(times)}
    n = np.arange(1, N + 1)
    for k, t in enumerate(samples_t):
        j = at[round(t / dt)]
        E = ref.E(s.y[:N, j], s.y[N:, j])
        h = E / E.sum()
        assert res["m2"][k] == pytest.approx(np.sum((n - site) ** 2 * h), rel=tol)
        assert res["participation"][k] == pytest.approx(1 / np.sum(h * h), rel=tol)
        assert res["energy"][k] == pytest.approx(H0, rel=tol)
    for k, t in enumerate((2.0, 11.0, T)):
        j = at[round(t / dt)]
        E = ref.E(s.y[:N, j], s.y[N:, j])
        assert np.abs(res["energy_profile"][k][1:-1] - E / E.sum()).max() < tol
    assert res["m2"][-1] > 5.0 and np.isnan(res["blow_up_time"])  # the energy has spread


def test_bead_energies_and_hamiltonian_by_hand():
    """Homogeneous fput4, beads 1..3, u = (0.5, -0.25, 0), p = (0, 1, 0): x = -0.5, 0.75,
    -0.25, 0 (contacts 1..4); E_n = p^2/2 + (V_n + V_{n+1})/2, H = sum p^2/2 + sum V."""
    ch = build_chain(np.ones(5), 1.0, FPUT4)
    u, p = np.array([0.0, 0.5, -0.25, 0.0, 0.0]), np.array([0.0, 0.0, 1.0, 0.0, 0.0])
    V = [hand("fput4", x)[2] for x in (-0.5, 0.75, -0.25, 0.0)]
    want = [(V[0] + V[1]) / 2, Fr(1, 2) + (V[1] + V[2]) / 2, (V[2] + V[3]) / 2]
    np.testing.assert_allclose(energies(ch, u, p)[1:4], [float(w) for w in want], rtol=1e-15)
    assert total_energy(ch, u, p) == pytest.approx(float(Fr(1, 2) + sum(V)), rel=1e-15)


# -- methods, the window, the tangent map, the stability check ----------------------------------

@pytest.mark.parametrize("model", list(MODELS))
def test_saba2c_corrector_is_fourth_order_on_the_fput_chains(model):
    """The corrector uses the FPUT stiffness: the energy error falls ~16x per halving of dt
    (a wrong stiffness leaves a second-order error)."""
    errs = []
    for dt in (0.2, 0.1):
        spec = _spec(model, **{"chain.N": 100, "integration.dt": dt, "integration.t_max": 40.0,
                               "excitation.amplitude": 1.0})
        errs.append(np.max(run_realization(spec, 0)["energy_error"]))
    assert 11 < errs[0] / errs[1] < 22, errs


@pytest.mark.parametrize("method", ["SABA2C", "SABA2", "ABA2", "ABA864", "YOSHIDA4"])
@pytest.mark.parametrize("model", list(MODELS))
def test_window_output_is_bit_identical(model, method):
    obs = {"profiles": {"times": [5.0, 40.0]}, "gaps": {"half_width": 5, "interval": 5.0},
           "velocities": {"times": [20.0], "realizations": [0]}}
    over = {"model": model, "integration.method": method, "chain.N": 600,
            "integration.t_max": 40.0, "excitation.amplitude": 1.4, "observe": obs}
    on = run_realization(spec_from_dict(small_spec(**over, **{"integration.window": True})), 0)
    off = run_realization(spec_from_dict(small_spec(**over, **{"integration.window": False})), 0)
    for key in on:
        np.testing.assert_array_equal(on[key], off[key], err_msg=key)
    assert np.isnan(on["blow_up_time"]) and on["gap_open"].shape[1] == 10


def test_gap_indicator_marks_where_the_hertz_contact_would_be_open():
    """An FPUT contact never opens; the gap observable keeps its definition delta' + x < 0."""
    ch = build_chain(np.ones(6), 1.0, FPUT3)  # delta' = 1
    u = np.array([0.0, 0.0, 1.5, 0.0, 0.2, 0.0])  # x = 0, -1.5, 1.5, -0.2, 0.2
    np.testing.assert_array_equal(gap_open(ch, u, np.arange(1, 6)), [0, 1, 0, 0, 0])
    c, k = np.zeros(6), np.zeros(6)
    _contact_forces_stiffness(FPUT3, u, ch.A, ch.invdelta, ch.K, ch.K3, ch.K4, c, k)
    assert c[2] == pytest.approx(float(hand("fput3", -1.5)[0]), rel=1e-15) and c[2] < 0


@pytest.mark.parametrize("model", list(MODELS))
def test_tangent_against_two_nearby_orbits(model):
    spec = _spec(model, **{"chain.N": 30, "integration.method": "ABA864",
                           "integration.dt": 0.02, "excitation.amplitude": 1.0,
                           "observe.lyapunov": {"initial": "random", "half_width": 4}})
    ch = make_chain(spec, 0)
    u, p = initial_state(spec, ch)
    w = initial_tangent(spec, ch, 0)
    a = Stepper(ch, "ABA864", 0.02)
    a.follow(w)
    d = 1e-8
    u2, p2, b = u + d * w.du, p + d * w.dp, Stepper(ch, "ABA864", 0.02)
    worst = 0.0
    for _ in range(5):
        a.advance(u, p, 100)
        b.advance(u2, p2, 100)
        tan = np.concatenate([w.du, w.dp])
        diff = np.concatenate([(u2 - u) / d, (p2 - p) / d])
        worst = max(worst, np.abs(diff - tan).max() / np.abs(tan).max())
    assert worst < 1e-6  # smooth forces: w + O(delta) (measured ~1e-8)
    assert np.abs(np.concatenate([w.du, w.dp])).max() > 0.1


@pytest.mark.parametrize("model", list(MODELS))
def test_stability_check_uses_the_linear_spectrum_and_the_fput_stiffness(model):
    fp, hm = make_chain(_spec(model), 0), make_chain(_spec("harmonic"), 0)
    rest = np.zeros(fp.N + 2)
    assert omega_max_bounds(fp, rest) == omega_max_bounds(hm, rest)  # the harmonic spectrum
    assert dt_limit(fp, rest, "SABA2C") == dt_limit(hm, rest, "SABA2C")
    u = np.random.default_rng(0).normal(0, 0.5, fp.N + 2)
    u[[0, -1]] = 0.0
    x = u[:-1] - u[1:]
    K4 = fp.K4[1:] if model == "fput4" else 0.0
    np.testing.assert_allclose(_stiffnesses(fp, u)[1:], fp.K[1:] + 2 * fp.K3[1:] * x
                               + 3 * K4 * x * x, rtol=1e-13)
    with pytest.raises(SpecError, match="stability limit"):
        check_time_step(_spec(model, **{"chain.alpha": 10.0, "integration.dt": 0.6}))
    assert check_time_step(_spec(model)) == []


# -- the spec, and the runaway of the unbounded potentials ---------------------------------------

@pytest.mark.parametrize("model", list(MODELS))
def test_no_fput_chain_without_precompression(model):
    with pytest.raises(SpecError) as e:
        _spec(model, **{"chain.precompression": False})
    msg = str(e.value)
    assert "\n" not in msg and f"'{model}'" in msg and "no expansion about F = 0" in msg
    assert e.value.exit_code == 2
    with pytest.raises(ValueError, match="no expansion about F = 0"):
        model_code(model, False)


@pytest.mark.parametrize("model,kind,amp", [("fput4", "displacement", 3.0),
                                            ("fput4", "momentum", -4.0),
                                            ("fput3", "displacement", 4.0)])
def test_runaway_of_a_large_excitation_is_flagged(model, kind, amp):
    """Past the barrier of the potential a stretched contact runs away to infinity in finite
    time (docs/STABILITY.md: from amplitudes ~1.7 - 3.5 on); the driver flags it, its later
    samples are NaN; 0.5 runs to t_max with a small energy error."""
    over = {"excitation.kind": kind, "chain.N": 400, "integration.dt": 0.05,
            "integration.t_max": 200.0, "ensemble.realizations": 1}
    spec = _spec(model, **{**over, "excitation.amplitude": amp})
    with np.errstate(all="ignore"):
        r = run_realization(spec, 0)
    bt = r["blow_up_time"]
    assert np.isfinite(bt) and bt < 50.0
    t = make_schedule(spec).samples * 0.05
    assert np.all(np.isnan(r["m2"][t > bt])) and np.all(np.isfinite(r["m2"][t < bt]))
    ok = run_realization(_spec(model, **{**over, "excitation.amplitude": math.copysign(0.5, amp)}),
                         0)
    assert np.isnan(ok["blow_up_time"]) and np.max(ok["energy_error"]) < 1e-6


def test_the_runaway_s_message_names_the_barrier(tmp_path):
    """An FPUT chain's blow-up line says that past the barrier no dt helps."""
    from granular_cli import run

    over = {"excitation.kind": "displacement", "excitation.amplitude": 4.0, "chain.N": 400,
            "integration.dt": 0.05, "integration.t_max": 50.0, "ensemble.realizations": 1}
    with np.errstate(all="ignore"):
        res = run(_spec("fput4", **over), output=tmp_path / "r.nc", n_jobs=1, progress=False)
    [line] = res.problems()
    assert line.startswith("realization 0 blew up at t = ") and "try integration.dt: " in line
    assert ("if it blows up at that dt too, a contact ran past the fput4 potential's barrier, "
            "which no dt mends (docs/STABILITY.md): use model hertz or a smaller amplitude") in line
