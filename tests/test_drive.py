"""A driven wall (excitation.kind: drive, docs/MODEL.md §9) against exact results: the wall's
motion, the energy balance H - H(0) = W_in at each method's order in dt, the evanescent
response above the band, u_n ∝ (-e^(-kappa))^n with cosh kappa = m w^2 / (2K) - 1, a resumed
run bit for bit, the wall forces, and every bad input in one line."""

import math

import numpy as np
import pytest
import xarray as xr

from conftest import small_spec
from granular_cli import SpecError, run, spec_from_dict
from granular_cli.numerics.integrators import wall_motion
from granular_cli.numerics.measures import total_energy
from granular_cli.numerics.stepper import Stepper
from granular_cli.physics.initial import initial_state, make_chain
from granular_cli.realization import StopRequested, run_realization
from conftest import StopAt as _StopAt

DRIVE = {"kind": "drive", "amplitude": 0.1, "frequency": 0.5, "ramp": 20.0}
HOMOGENEOUS = {"kind": "periodic", "pattern": [0], "kinds": [{"radius": 1.0}]}  # K' = 1/4, m = 1


def test_the_wall_moves_as_a_ramped_sine():
    d = np.array([0.3, 2.0, 10.0])  # a, w, T
    for t in (0.0, 2.5, 7.0, 10.0, 13.0):
        r, dr = ((math.sin(math.pi * t / 20) ** 2, math.pi / 20 * math.sin(math.pi * t / 10))
                 if t < 10 else (1.0, 0.0))
        u0, v0 = wall_motion(d, t)
        assert u0 == pytest.approx(0.3 * r * math.sin(2 * t), abs=1e-15)
        assert v0 == pytest.approx(0.3 * (dr * math.sin(2 * t) + 2 * r * math.cos(2 * t)),
                                   abs=1e-15)
    assert wall_motion(np.array([0.3, 2.0, 0.0]), 1.0) == pytest.approx(
        (0.3 * math.sin(2.0), 0.6 * math.cos(2.0)))  # T = 0: no ramp


@pytest.mark.parametrize("method, order", [("ABA2", 2), ("SABA2", 2), ("ABA864", 4),
                                           ("YOSHIDA4", 4)])
def test_the_energy_balance_holds_to_the_method_s_order(method, order):
    """H(t) - H(0) - W_in(t) falls as dt^order: the stages at their times in the extended
    phase space, the wall's work taken at each kick."""
    c = make_chain(spec_from_dict(small_spec(**{"chain.N": 100})), 0)
    errors = []
    for dt in (0.1, 0.05):
        u, p = np.zeros(c.N + 2), np.zeros(c.N + 2)
        st = Stepper(c, method, dt, window=True, start=1)
        st.drive(0.5, 0.8, 20.0)
        st.advance(u, p, int(round(40 / dt)), 0)
        assert u[0] == pytest.approx(wall_motion(np.array([0.5, 0.8, 20.0]), 40.0)[0])
        errors.append(abs(total_energy(c, u, p) - st.work[0]))
    assert st.work[0] > 0.01  # the wall did put energy in
    assert 2 ** order * 0.85 < errors[0] / errors[1] < 2 ** order * 1.15, errors


def test_above_the_band_the_response_decays_alternating():
    """Homogeneous harmonic chain (K = 1/4, m = 1: band top 1), driven at w = 1.3 after a slow
    ramp: u_n = a (-e^(-kappa))^n sin(w t), cosh kappa = m w^2 / (2K) - 1 = 2.38."""
    s = spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 80,
                                     "chain.beads": HOMOGENEOUS}))
    c = make_chain(s, 0)
    w, a = 1.3, 0.01
    kappa = math.acosh(w * w / (2 * 0.25) - 1)
    u, p = np.zeros(c.N + 2), np.zeros(c.N + 2)
    st = Stepper(c, "ABA864", 0.02, window=False)
    st.drive(a, w, 300.0)
    steps = int(round(400.0 / 0.02))
    st.advance(u, p, steps, 0)
    t = steps * 0.02
    assert abs(math.sin(w * t)) > 0.3  # not near a node of the sine
    # beads 1..3 (deeper ones hold e^(-4 kappa) ~ 2e-3 of a: the ramp's leftover waves show)
    np.testing.assert_allclose(u[1:4] / u[0:3], -math.exp(-kappa), rtol=5e-4)
    assert u[0] == pytest.approx(a * math.sin(w * t), rel=1e-12)


def test_a_driven_run_records_the_work_and_the_wall_forces_and_resumes_bit_for_bit(tmp_path):
    base = {"model": "harmonic", "chain.N": 100, "ensemble.realizations": 1,
            "excitation": DRIVE, "integration.method": "SABA2", "integration.t_max": 300.0}
    s = spec_from_dict(small_spec(**base))
    ref = run_realization(s, 0)
    H, W = ref["energy"], ref["work_in"]
    assert W[-1] > 1e-4 and np.all(np.abs(H - W) <= 1e-3 * np.maximum(np.abs(H), 1e-6))
    assert np.nanmax(ref["energy_error"]) < 1e-3
    # the right wall feels the chain once the front has crossed it (c = 0.5 sites / time)
    assert np.abs(ref["wall_force_right"][-1]) > 0
    from granular_cli.observe import make_schedule
    sched = make_schedule(s)
    times = sched.samples * sched.dt
    np.testing.assert_allclose(ref["wall_position"],
                               [wall_motion(np.array([0.1, 0.5, 20.0]), t)[0] for t in times],
                               rtol=1e-12, atol=1e-16)
    stop = _StopAt(k=40)
    with pytest.raises(StopRequested):
        run_realization(s, 0, resumable=stop)
    assert float(stop.state["_work"]) > 0  # W_in goes into the saved state
    again = run_realization(s, 0, resumable=_StopAt(state=stop.state))
    for k in ("energy", "work_in", "wall_force_left", "wall_force_right", "m2"):
        np.testing.assert_array_equal(again[k], ref[k], err_msg=k)
    out = run(s, output=tmp_path / "d.nc", n_jobs=1, progress=False)
    assert not out.warning_lines()  # the drive's wall is meant to have energy
    with xr.open_dataset(out.path) as ds:
        assert ds["wall_force_left"].attrs["units"] == "1" and "in units of F" in \
            ds["wall_force_left"].attrs["long_name"]
        assert "balance |H(t) - H(0) - W_in| over" in ds["energy_error"].attrs["long_name"]
        from granular_cli import AnalysisParams, analyze
        a = analyze(ds, AnalysisParams(n_bootstrap=0))
        assert "energy balance |H(t) - H(0) - W_in| of" in \
            a["energy_error_max"].attrs["long_name"]


def test_the_energy_error_names_the_balance_where_h_changes_by_design():
    """Conserved H: |H(t) - H(0)| / H(0), as every earlier file says; a drive or dashpots:
    the balance's error (docs/MODEL.md §9)."""
    from granular_cli.observe.series import Series

    def long_names(**over):
        spec = spec_from_dict(small_spec(**over))
        return {v.name: v.long_name for v in Series().variables(spec)}

    plain = long_names()
    assert plain["energy_error"] == "relative energy error |H(t) - H(0)| / H(0)"
    assert plain["energy"].startswith("total energy H (the conserved Hamiltonian)")
    drive = {"model": "harmonic", "excitation": DRIVE, "integration.method": "SABA2"}
    damp = {"dissipation": {"kind": "dashpot", "gamma": 0.1}}
    # each scene names the terms it has, and the scale check_energy divides by
    for over, h, err in (
            (drive, "fed by the driven wall",
             "|H(t) - H(0) - W_in| over the largest of |H(0)|, |H|, W_in and K'_1 a^2 / 2"),
            (damp, "drained by the dashpots",
             "|H(t) - H(0) + W_diss| over the largest of |H(0)|, |H| and W_diss"),
            ({**drive, **damp}, "fed by the driven wall and drained by the dashpots",
             "|H(t) - H(0) - W_in + W_diss| over the largest of |H(0)|, |H|, W_in, W_diss and "
             "K'_1 a^2 / 2")):
        names = long_names(**over)
        assert names["energy_error"] == f"relative error of the energy balance {err}", over
        assert names["energy"].startswith(f"total energy H of the chain ({h})"), over
    # the analysis' largest error of each realization: the balance the run file's variables say
    from granular_cli.analysis import AnalysisParams, Reduction
    from granular_cli.analysis.spreading import reduce_energy_error

    t = np.array([1.0, 2.0, 3.0])
    for extra, terms in ((set(), None), ({"work_in"}, "|H(t) - H(0) - W_in|"),
                         ({"dissipated"}, "|H(t) - H(0) + W_diss|"),
                         ({"work_in", "dissipated"}, "|H(t) - H(0) - W_in + W_diss|")):
        ds = xr.Dataset({k: (("realization", "time"), np.zeros((2, 3)))
                         for k in {"energy_error"} | extra},
                        coords={"realization": [0, 1], "time": t})
        out, _, _ = reduce_energy_error(Reduction(ds, AnalysisParams(), "x", 10, 2, t, 2))
        name = out["energy_error_max"][2]["long_name"]
        assert name == (f"largest relative error of the energy balance {terms} of each "
                        f"realization" if terms else
                        "largest |H(t)-H(0)|/H(0) of each realization"), extra


def test_the_wall_force_is_six_times_the_contact_s_normalized_force():
    from granular_cli.observe.drive import contact_force

    c = make_chain(spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 4})), 0)
    u = np.array([0.2, -0.1, 0.0, 0.05, 0.3, 0.0])
    assert contact_force(c, u, 1) == pytest.approx(6 * c.K[1] * 0.3, rel=1e-14)
    assert contact_force(c, u, 5) == pytest.approx(6 * c.K[5] * 0.3, rel=1e-14)


@pytest.mark.parametrize("over, message", [
    ({"excitation": {"kind": "drive", "amplitude": 0.1}},
     "kind drive needs excitation.frequency w > 0"),
    ({"excitation": {**DRIVE, "site": 3}}, "excitation.site has no meaning there"),
    ({"excitation": {**DRIVE, "energy": 1.0}}, "excitation.energy has no meaning there"),
    ({"excitation": {**DRIVE, "ramp": -1.0}}, "excitation.ramp"),
    ({"excitation": {"kind": "displacement", "ramp": 5.0}},
     "excitation.ramp needs kind: drive (got kind displacement)"),
    ({"excitation": DRIVE, "integration.method": "SABA2C"},
     "SABA2C's corrector has no work term for a moving wall; allowed: SABA2, ABA2"),
    ({"excitation": DRIVE, "integration.method": "SABA2", "observe": {"lyapunov": {}}},
     "observe.lyapunov: the tangent map of a driven wall is not here yet"),
])
def test_bad_drives_are_one_line(over, message):
    with pytest.raises(SpecError) as e:
        spec_from_dict(small_spec(**{"integration.method": "SABA2", **over}))
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_a_spec_without_a_drive_keeps_its_text_and_hash():
    s = spec_from_dict(small_spec())
    assert "ramp" not in s.to_yaml() and "beads" not in s.to_yaml()


# -- dissipation: dashpots across the closed contacts ------------------------------------------

def _mode_chain(N=30, k=5):
    s = spec_from_dict(small_spec(**{
        "model": "harmonic", "chain.N": N, "chain.beads": HOMOGENEOUS,
        "excitation": {"kind": "mode", "mode": k, "amplitude": 0.01}}))
    return s, make_chain(s, 0)


def test_a_dashpot_damps_a_mode_at_g_times_its_laplacian_eigenvalue():
    """Homogeneous harmonic chain, mode k: stiffness and dashpots share the Laplacian L of the
    contacts (fixed walls), so the mode stays one and E ∝ e^(-g lambda_k t), lambda_k =
    2 - 2 cos(k pi / (N + 1)) its eigenvalue of L (unit weights)."""
    s, c = _mode_chain()
    u, p = initial_state(s, c)
    E0, g = total_energy(c, u, p), 0.02
    lam = 2 - 2 * math.cos(5 * math.pi / 31)
    st = Stepper(c, "ABA864", 0.05, window=False)
    st.damp(g, False)
    t, E = [], []
    for j in range(200):
        st.advance(u, p, 20, 20 * j)
        t.append(j + 1.0)
        E.append(total_energy(c, u, p))
    slope = np.polyfit(t, np.log(np.array(E) / E0), 1)[0]
    assert slope == pytest.approx(-g * lam, rel=5e-3)
    assert abs(E[-1] - E0 + st.work[1]) < 1e-10 * E0  # what they took is what H lost
    with pytest.raises(ValueError, match="window=False"):
        Stepper(c, "ABA2", 0.1, window=True, start=1).damp(g, False)


def test_with_dashpots_the_trajectory_is_second_order_and_the_balance_the_method_s():
    """Strang's splitting around each step: the state converges as dt^2 whatever the method;
    the dashpots' substep keeps its energy identity exactly, so the balance
    H - H(0) - W_in + W_diss is the method's own (ABA2: dt^2), the drive's work included."""
    s, c = _mode_chain()

    def final(dt, method, drive=False):
        u, p = initial_state(s, c)
        st = Stepper(c, method, dt, window=False)
        st.damp(0.3, False)
        if drive:
            st.drive(0.01, 0.7, 5.0)
        st.advance(u, p, int(round(20 / dt)), 0)
        E0 = total_energy(c, *initial_state(s, c))
        return u.copy(), abs(total_energy(c, u, p) - E0 - st.work[0] + st.work[1]), st.work

    ref = final(0.0125, "ABA864")[0]
    e = [np.abs(final(dt, "ABA864")[0] - ref).max() for dt in (0.1, 0.05)]
    assert 3.4 < e[0] / e[1] < 4.6, e
    b = [final(dt, "ABA2", drive=True)[1] for dt in (0.1, 0.05)]
    assert 3.6 < b[0] / b[1] < 4.4, b
    work = final(0.05, "ABA2", drive=True)[2]
    assert work[0] > 0 and work[1] > 0


def test_a_damped_run_records_what_the_dashpots_took(tmp_path):
    s = spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 100,
                                     "ensemble.realizations": 1, "integration.t_max": 100.0,
                                     "integration.method": "SABA2",
                                     "dissipation": {"kind": "dashpot", "gamma": 0.1}}))
    out = run_realization(s, 0)
    H, D = out["energy"], out["dissipated"]
    c = make_chain(s, 0)
    E0 = total_energy(c, *initial_state(s, c))
    np.testing.assert_allclose(H + D, E0, rtol=1e-3)
    assert D[-1] > 0.1 * E0 and np.all(np.diff(D) >= 0)
    assert "work_in" not in out  # no drive


def _hertz_mode_chain(radius=1.5, N=30, k=5, amplitude=1e-3):
    beads = {"kind": "periodic", "pattern": [0], "kinds": [{"radius": radius}]}
    s = spec_from_dict(small_spec(**{
        "chain.N": N, "chain.beads": beads,
        "excitation": {"kind": "mode", "mode": k, "amplitude": amplitude}}))
    return s, make_chain(s, 0)


def test_kuwabara_kono_damps_a_small_mode_at_the_overlaps_square_roots():
    """A homogeneous precompressed Hertz chain of beads of radius 1.5 (mass m = 1.5^3; static
    overlaps delta'_c != 1 in the normalized unit, another at the two walls), its mode 5 phi
    at a small amplitude: each contact's Kuwabara-Kono dashpot g [delta'_c + x_c]^(1/2) is
    g sqrt(delta'_c) to O(x), and a lightly damped mode loses energy at the rate
    g sum_c w_c (phi_{c-1} - phi_c)^2 / (m sum_n phi_n^2), w_c = sqrt(delta'_c) (phi_0 =
    phi_{N+1} = 0); linear dashpots (w_c = 1) at the same rate with unit weights."""
    s, c = _hertz_mode_chain()
    m = 1.0 / c.invm[1]
    assert np.allclose(c.invm[1:-1], 1.0 / m) and abs(m - 1) > 1
    u, p = initial_state(s, c)
    phi = u.copy()  # the mode's shape (walls 0)
    g = 0.05
    d = phi[:-1] - phi[1:]  # phi_{c-1} - phi_c, c = 1 .. N+1
    weights = {True: np.sqrt(c.delta[1:]), False: np.ones(c.N + 1)}
    assert abs(weights[True][1] - 1) > 0.05 and weights[True][0] != weights[True][1]
    for root in (True, False):
        u, p = initial_state(s, c)
        E0 = total_energy(c, u, p)
        st = Stepper(c, "ABA864", 0.05, window=False)
        st.damp(g, True, root)
        t, E = [], []
        for j in range(200):
            st.advance(u, p, 20, 20 * j)
            t.append(j + 1.0)
            E.append(total_energy(c, u, p))
        rate = -np.polyfit(t, np.log(np.array(E) / E0), 1)[0]
        want = g * np.sum(weights[root] * d * d) / (m * np.sum(phi * phi))
        assert rate == pytest.approx(want, rel=5e-3), root
        assert abs(E[-1] - E0 + st.work[1]) < 1e-8 * E0  # what they took is what H lost


def test_kuwabara_kono_balance_is_the_method_s_order_and_open_contacts_take_nothing():
    """Kuwabara-Kono dashpots after a displacement (F > 0): the balance H - H(0) + W_diss of
    ABA2 falls as dt^2 while no gap opens (u = 0.1); where gaps open (u = 1) the balance still
    holds to 1e-4 of the energy while the dashpots take more than 1 % of it."""
    def run(amp, dt, kind="kuwabara_kono"):
        s = spec_from_dict(small_spec(**{
            "chain.N": 60, "ensemble.realizations": 1, "integration.t_max": 40.0,
            "integration.method": "ABA2", "integration.dt": dt, "excitation.amplitude": amp,
            "output.points_per_decade": 5, "dissipation": {"kind": kind, "gamma": 0.2}}))
        out = run_realization(s, 0)
        c = make_chain(s, 0)
        E0 = total_energy(c, *initial_state(s, c))
        return abs(out["energy"][-1] - E0 + out["dissipated"][-1]) / E0, out["dissipated"][-1] / E0
    b = [run(0.1, dt)[0] for dt in (0.02, 0.01)]
    assert 3.5 < b[0] / b[1] < 4.5, b
    err, took = run(1.0, 0.01)
    assert err < 1e-4 and took > 0.01


@pytest.mark.parametrize("over, message", [
    ({"dissipation": {"kind": "dashpot", "gamma": -1.0}}, "dissipation.gamma"),
    ({"model": "harmonic", "dissipation": {"kind": "kuwabara_kono", "gamma": 0.1}},
     "dissipation.kind kuwabara_kono weights each dashpot by the square root"),
    ({"dissipation": {"kind": "viscous", "gamma": 1.0}}, "dissipation.kind"),
    # a misspelt required key is told as the typo, not as its own key missing
    ({"dissipation": {"kind": "dashpot", "gama": 1.0}},
     "unknown key 'dissipation.gama' (allowed here: kind, gamma)"),
    ({"dissipation": {"kind": "dashpot", "gamma": 0.1}, "observe": {"lyapunov": {}}},
     "observe.lyapunov: the tangent map of the dashpots is not here yet"),
])
def test_bad_dissipation_is_one_line(over, message):
    with pytest.raises(SpecError) as e:
        spec_from_dict(small_spec(**{"integration.method": "SABA2", **over}))
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


# -- what experiments measure: the transmission -------------------------------------------

def test_the_transmission_is_the_rms_of_each_wall_s_late_force():
    from granular_cli.analysis.context import AnalysisParams, Reduction
    from granular_cli.analysis.scene import reduce_transmission

    t = np.linspace(500, 1000, 801)
    right = np.stack([0.3 * np.sin(0.8 * t), 0.5 * np.sin(0.8 * t)])  # RMS 0.3/√2, 0.5/√2
    left = np.stack([2.0 * np.sin(0.8 * t + 1), 2.0 * np.sin(0.8 * t + 1)])
    ds = xr.Dataset({"late_force_right": (("realization", "force_time"), right),
                     "late_force_left": (("realization", "force_time"), left)})
    out, _, attrs = reduce_transmission(Reduction(ds, AnalysisParams(), "x", 10, 2,
                                                  np.array([1.0]), 2))
    np.testing.assert_allclose(out["force_rms_right"][1], np.array([0.3, 0.5]) / math.sqrt(2),
                               rtol=2e-3)
    assert attrs["force_rms_right_mean"] == pytest.approx(0.4 / math.sqrt(2), rel=2e-3)
    assert attrs["force_rms_right_se"] == pytest.approx(0.1 / math.sqrt(2), rel=2e-2)
    assert attrs["transmission"] == pytest.approx(0.2, rel=2e-3)  # 0.4 / 2


def test_the_energy_kept_is_h_over_h0_and_a_driven_chain_has_none():
    """energy_left = H(t) / H(0), H(0) = H + W_diss at the first sample: by hand for two
    realizations; a driven chain (work_in) starts at rest, H(0) = 0, and gets none."""
    from granular_cli.analysis.context import AnalysisParams, Reduction
    from granular_cli.analysis.scene import reduce_dissipated

    H = np.array([[0.9, 0.5, 0.25], [1.8, 1.0, 1.0]])
    D = np.array([[0.1, 0.5, 0.75], [0.2, 1.0, 1.0]])  # H(0) = 1 and 2
    ds = xr.Dataset({"energy": (("realization", "time"), H),
                     "dissipated": (("realization", "time"), D)})
    ctx = Reduction(ds, AnalysisParams(), "x", 10, 2, np.array([1.0, 2.0, 3.0]), 2)
    out, _, attrs = reduce_dissipated(ctx)
    np.testing.assert_allclose(out["energy_left_mean"][1], [0.9, 0.5, 0.375])
    assert attrs["energy_left_last"] == pytest.approx(0.375)
    driven = ds.assign(work_in=(("realization", "time"), np.ones_like(H)))
    ctx = Reduction(driven, AnalysisParams(), "x", 10, 2, np.array([1.0, 2.0, 3.0]), 2)
    assert reduce_dissipated(ctx) == ({}, {}, {})


def test_the_transmission_plot_draws_each_frequency_and_the_gaps():
    from granular_cli.plots import KINDS

    runs = [xr.Dataset(attrs={"excitation_frequency": w, "force_rms_right_mean": f,
                              "force_rms_right_se": 0.0, "label": "x",
                              "spec": "excitation: {amplitude: 0.01}"})
            for w, f in ((0.3, 1e-2), (0.7, 1e-5), (1.1, 3e-3))]
    modes = xr.Dataset({"gap_low_mean": ("band_gap", [0.576]),
                        "gap_high_mean": ("band_gap", [0.992])})
    fig = KINDS["transmission"](runs + [modes])
    ax = fig.axes[0]
    line = ax.containers[0].lines[0]
    np.testing.assert_allclose(line.get_xdata(), [0.3, 0.7, 1.1])
    np.testing.assert_allclose(line.get_ydata(), [1e-2, 1e-5, 3e-3])
    spans = [p for p in ax.patches if p.get_label().startswith("gap of the linear chain")]
    assert len(spans) == 1
    x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
    assert (x0, x1) == pytest.approx((0.576, 0.992))


def test_the_transmission_plot_refuses_the_bands_of_another_chain():
    """The bands shaded are those of the runs' beads: the same beads whatever the keys that do
    not enter them (a seed, the static force in newtons, a kind's material written out as
    the chain's own); another pattern or no precompression refused."""
    import yaml

    from granular_cli.plots import KINDS, PlotError

    def spec(pattern, seed=1, light=None, **chain):
        kinds = [{"radius": 1.0}, light or {"radius": 1.0, "density_kg_m3": 2700.0}]
        return yaml.safe_dump({"chain": {"N": 60, **chain,
                                         "beads": {"kind": "periodic", "pattern": pattern,
                                                   "kinds": kinds}},
                               "ensemble": {"seed": seed}})
    runs = [xr.Dataset(attrs={"excitation_frequency": w, "force_rms_right_mean": 1e-3,
                              "label": "dimer", "spec": spec([0, 1])}) for w in (0.3, 0.7)]

    def modes(*args, **kw):
        return xr.Dataset({"gap_low_mean": ("band_gap", [0.5]),
                           "gap_high_mean": ("band_gap", [0.9])},
                          attrs={"spec": spec(*args, **kw), "label": "m"})
    KINDS["transmission"](runs + [modes([0, 1], seed=2)])  # a periodic chain: no seed in it
    KINDS["transmission"](runs + [modes([0, 1], force_N=2.0)])  # the same normalized chain
    KINDS["transmission"](runs + [modes([0, 1], light={"radius": 1.0, "density_kg_m3": 2700.0,
                                                       "youngs_modulus_Pa": 193e9})])
    for other in (modes([0, 1, 1]),  # a trimer's bands
                  modes([0, 1], light={"radius": 1.0, "density_kg_m3": 2600.0}),
                  modes([1, 0])):  # the light bead first
        with pytest.raises(PlotError, match="is of another chain than the run 'dimer'"):
            KINDS["transmission"](runs + [other])
    sonic = [r.assign_attrs(spec=spec([0, 1], precompression=False)) for r in runs]
    with pytest.raises(PlotError, match="is of another chain than the run 'dimer'"):
        KINDS["transmission"](sonic + [modes([0, 1])])  # no linear spectrum without F


def test_status_times_a_drive_and_dashpots(tmp_path):
    import yaml
    from click.testing import CliRunner

    from granular_cli.cli import main

    for over in ({"excitation": DRIVE, "integration.method": "SABA2"},
                 {"dissipation": {"kind": "dashpot", "gamma": 0.1}}):
        f = tmp_path / "s.yaml"
        f.write_text(yaml.safe_dump(small_spec(**over)))
        res = CliRunner().invoke(main, ["status", str(f), "-j", "1"])
        assert res.exit_code == 0 and "compute: about" in res.output, res.output
        # a damped chain is integrated whole (no window); a drive's energy enters at a wall
        if "dissipation" in over:
            assert "the whole chain every step" in res.output, res.output
        else:
            assert "walls: not forecast (a driven wall: the energy enters at a wall)" in \
                res.output and "F = 0" not in res.output, res.output


def test_the_run_label_names_the_drive_and_the_dashpots():
    from granular_cli.analysis.summary import run_label

    drive = spec_from_dict(small_spec(**{"excitation": DRIVE, "integration.method": "SABA2"}))
    damped = spec_from_dict(small_spec(**{"dissipation": {"kind": "dashpot", "gamma": 0.01}}))
    base = {"model": "hertz", "alpha": 2.0, "precompression": 1}
    assert run_label({**base, "excitation": "drive", "amplitude": 0.1,
                      "excitation_frequency": 0.5, "spec": drive.to_yaml()}) == \
        "Hertz α=2 drive w=0.5 a=0.1"
    assert run_label({**base, "excitation": "displacement", "amplitude": 1.0,
                      "spec": damped.to_yaml()}) == "Hertz α=2 u=1 g=0.01"
    kk = spec_from_dict(small_spec(**{"dissipation": {"kind": "kuwabara_kono", "gamma": 0.01}}))
    assert run_label({**base, "excitation": "displacement", "amplitude": 1.0,
                      "spec": kk.to_yaml()}) == "Hertz α=2 u=1 g_KK=0.01"


def test_the_late_forces_are_sampled_sixteen_times_a_period_over_the_second_half():
    from granular_cli.observe import make_schedule

    s = spec_from_dict(small_spec(**{"excitation": DRIVE, "integration.method": "SABA2",
                                     "integration.dt": 0.05, "integration.t_max": 400.0}))
    steps = make_schedule(s).wall_forces
    period_steps = 2 * math.pi / 0.5 / 0.05  # 251.3 steps a period: 16 samples, 16 apart
    assert np.all(np.diff(steps) == round(period_steps / 16)) and steps[-1] == 8000
    assert steps[0] >= 4000 and steps[0] - 16 < 4000  # from t_max / 2 on
    long = spec_from_dict(small_spec(**{"excitation": DRIVE, "integration.method": "SABA2",
                                        "integration.dt": 0.05, "integration.t_max": 1e5}))
    assert make_schedule(long).wall_forces.size <= 4097  # at most 4096 intervals


@pytest.mark.parametrize("method", ["ABA2", "ABA864"])
def test_a_driven_chain_with_the_window_is_the_whole_chain_bit_for_bit(method):
    """The chain starts at rest and the wall pushes bead 1: the window must hold what the push
    reaches before its first check."""
    c = make_chain(spec_from_dict(small_spec(**{"chain.N": 100})), 0)
    out = []
    for window in (True, False):
        u, p = np.zeros(c.N + 2), np.zeros(c.N + 2)
        st = Stepper(c, method, 0.1, window=window, start=1 if window else None)
        st.drive(0.5, 0.8, 0.0)
        for k in range(5):
            st.advance(u, p, 8, 8 * k)
        out.append((u.copy(), p.copy(), st.work.copy()))
    for a, b in zip(*out):
        np.testing.assert_array_equal(a, b)
    assert np.count_nonzero(out[0][0][1:-1]) > 30  # the push got well into the chain


def test_the_scene_chooses_its_boundary_and_the_driven_walls_numbers():
    """boundaries.boundary_of: the fixed walls unless the excitation is a drive; the driven
    wall's stage-loop array [a, w, T], its balance floor (1/2) K_1 a^2 by hand, and its motion
    compiled in bit for bit as the plain formula gives it."""
    from granular_cli.physics import boundaries

    assert boundaries.boundary_of(spec_from_dict(small_spec())) is boundaries.FIXED
    assert not boundaries.FIXED.moves and boundaries.FIXED.energy_scale(2.0) == 0.0
    s = spec_from_dict(small_spec(**{"excitation": {"kind": "drive", "amplitude": 0.02,
                                                    "frequency": 0.7, "ramp": 30.0},
                                     "integration.method": "SABA2"}))
    wall = boundaries.boundary_of(s)
    assert wall == boundaries.DrivenWall(amplitude=0.02, frequency=0.7, ramp=30.0)
    assert wall.moves and wall.name == "driven"
    assert np.array_equal(wall.drive, [0.02, 0.7, 30.0])
    assert wall.energy_scale(0.25) == pytest.approx(0.5 * 0.25 * 0.02 ** 2, rel=1e-15)
    for t in (0.0, 7.5, 30.0, 41.3):
        assert wall_motion(wall.drive, t) == boundaries.wall_motion(wall.drive, t)
    # at t = T / 2 the ramp is sin^2(pi / 4) = 1/2 and its slope pi / (2T)
    u0, v0 = boundaries.wall_motion(wall.drive, 15.0)
    assert u0 == pytest.approx(0.02 * 0.5 * math.sin(0.7 * 15.0), rel=1e-14)
    assert v0 == pytest.approx(0.02 * (math.pi / 60.0 * math.sin(10.5)
                                       + 0.5 * 0.7 * math.cos(10.5)), rel=1e-14)


def test_the_summary_says_the_wall_forces_and_the_energy_kept():
    from granular_cli.analysis import format_summary, summary_row

    def analysis(**attrs):
        return xr.Dataset({"participation_star": ((), 3.0)},
                          attrs={"source_run": "r/run.nc", "label": "x", **attrs})
    driven = analysis(excitation_frequency=0.7, force_rms_left_mean=0.02, force_rms_left_se=1e-3,
                      force_rms_right_mean=1e-5, force_rms_right_se=2e-6, transmission=5e-4)
    text = format_summary([summary_row(driven), summary_row(analysis(energy_left_last=0.0601))])
    assert ("run.nc: drive w = 0.7: RMS wall force left 0.02 ± 0.001, right 1e-05 ± 2e-06 "
            "(units of F, second half of the run); transmission right/left 0.0005") in text
    assert "run.nc: dashpots: H(t_max) / H(0) = 0.0601 (the energy kept)" in text
    assert "drive w" not in format_summary([summary_row(analysis())])
    # a scene's label is longer than the parameters column's 28 characters: printed whole, the
    # columns after it moved along in the header too
    long = "Hertz periodic drive w=0.2 a=0.001 dashpot g=0.01"
    head, _, row = format_summary([summary_row(analysis(label=long)), summary_row(analysis())]
                                  ).splitlines()[:3]
    assert f" {long} " in row and row.index(long) + len(long) + 4 == head.index(" R ") + 1
