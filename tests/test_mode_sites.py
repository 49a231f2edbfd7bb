"""Excitations chosen in mode space (docs/MODES.md): the bead chosen by its share of the
highest-frequency modes (excitation.overlap) and the amplitude solved from an energy
(excitation.energy), against closed forms and dense eigen-solutions written out here."""

import math

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import spec_from_dict
from granular_cli.chain import HARMONIC, build_chain, draw_radii
from granular_cli.cli import main
from granular_cli.initial import initial_state, make_chain, solve_amplitude, turned_site
from granular_cli.measures import total_energy
from granular_cli.modes import band_shares, overlap_site
from granular_cli.spec import SpecError


def dense_D(chain):
    """D = M^-1/2 L M^-1/2 built here, L the walls-fixed stiffness (bead n at row n - 1)."""
    N, K, m = chain.N, chain.K, 1.0 / chain.invm[1:-1]
    L = np.zeros((N, N))
    for n in range(1, N + 1):
        L[n - 1, n - 1] = K[n] + K[n + 1]
        if n < N:
            L[n - 1, n] = L[n, n - 1] = -K[n + 1]
    s = 1.0 / np.sqrt(m)
    return s[:, None] * L * s[None, :]


def dense_modes(chain):
    """(lambda, U) of D (columns of U: v_k, ascending)."""
    return np.linalg.eigh(dense_D(chain))


def energy_spec(**over):
    """small_spec with excitation.energy in place of the amplitude."""
    d = small_spec(**over)
    del d["excitation"]["amplitude"]
    return d


# -- the band share of a bead ------------------------------------------------------------------

def test_band_shares_of_the_homogeneous_chain_are_the_closed_forms():
    """alpha = 1: v_{k,n} = sqrt(2/(N+1)) sin(k n pi/(N+1)), omega_k^2 = sin^2(k pi/(2(N+1)))
    (K = 1/4, m = 1), D_nn = 1/2.  The top nb = round(0.25 N) = 8 of N = 31 modes."""
    N, nb = 31, 8
    chain = build_chain(np.ones(N + 2), 1.0, HARMONIC)
    sites = np.array([1, 5, 16, 30])
    k = np.arange(N - nb + 1, N + 1)[None, :]
    v2 = 2.0 / (N + 1) * np.sin(k * sites[:, None] * np.pi / (N + 1)) ** 2
    w2 = np.sin(k * np.pi / (2 * (N + 1))) ** 2
    np.testing.assert_allclose(band_shares(chain, 0.25, sites, "momentum"), v2.sum(axis=1),
                               rtol=1e-10)
    np.testing.assert_allclose(band_shares(chain, 0.25, sites, "displacement"),
                               (w2 * v2).sum(axis=1) / 0.5, rtol=1e-10)
    # the whole spectrum takes all of either excitation's energy (completeness)
    np.testing.assert_allclose(band_shares(chain, 1.0, sites, "momentum"), 1.0, rtol=1e-12)
    np.testing.assert_allclose(band_shares(chain, 1.0, sites, "displacement"), 1.0, rtol=1e-12)


def test_extended_modes_grow_the_sub_chain_to_the_whole_chain():
    """The homogeneous chain's modes are extended: no sub-chain shorter than the chain gives
    the closed form (N = 300, far longer than the first margin), so the margin must grow."""
    N, nb = 300, 30
    chain = build_chain(np.ones(N + 2), 1.0, HARMONIC)
    sites = np.array([149, 150, 151])
    k = np.arange(N - nb + 1, N + 1)[None, :]
    v2 = 2.0 / (N + 1) * np.sin(k * sites[:, None] * np.pi / (N + 1)) ** 2
    np.testing.assert_allclose(band_shares(chain, 0.1, sites, "momentum"), v2.sum(axis=1),
                               rtol=1e-10)


def test_the_sub_chain_gives_the_whole_chains_shares_for_localized_modes(monkeypatch):
    """alpha = 2, N = 3000: the default margin against a sub-chain that is the whole chain."""
    import granular_cli.modes as modes

    chain = build_chain(draw_radii(3000, 2.0, 1, 0), 2.0, HARMONIC)
    sites = np.arange(1400, 1601)
    near = band_shares(chain, 0.1, sites, "displacement")
    monkeypatch.setattr(modes, "SHARE_MARGIN", 3000)
    whole = band_shares(chain, 0.1, sites, "displacement")
    np.testing.assert_allclose(near, whole, rtol=0, atol=1e-11)
    assert near.max() > 0.9 and near.min() < 1e-6  # localized top modes, and beads they avoid


def test_band_shares_of_a_disordered_chain_are_the_dense_solutions_modal_energies():
    """The share is E_band / E of the state itself: project a unit kick and a unit
    displacement of each bead on the dense modes and sum the top band's energies."""
    radii = draw_radii(80, 3.0, 11, 0)
    chain = build_chain(radii, 3.0, HARMONIC)
    lam, U = dense_modes(chain)
    m = 1.0 / chain.invm[1:-1]
    nb = 16  # round(0.2 * 80)
    for n in (3, 40, 77):
        Q = U[n - 1] * math.sqrt(m[n - 1])  # u = e_n: Q = V^T M^1/2 u
        Pi = U[n - 1] * math.sqrt(m[n - 1])  # p = m e_n: Pi = V^T M^-1/2 p
        E_disp, E_kick = 0.5 * lam * Q ** 2, 0.5 * Pi ** 2
        share = band_shares(chain, 0.2, np.array([n]), "displacement")[0]
        assert share == pytest.approx(E_disp[-nb:].sum() / E_disp.sum(), rel=1e-9)
        share = band_shares(chain, 0.2, np.array([n]), "momentum")[0]
        assert share == pytest.approx(E_kick[-nb:].sum() / E_kick.sum(), rel=1e-9)


def test_overlap_site_is_the_largest_or_smallest_share_in_the_stretch():
    chain = build_chain(draw_radii(120, 2.0, 3, 4), 2.0, HARMONIC)
    lam, U = dense_modes(chain)
    nb = 12
    share = (lam[-nb:] * U[:, -nb:] ** 2).sum(axis=1) / np.diag(dense_D(chain))
    stretch = np.arange(60 - 15, 60 + 16)
    best = stretch[np.argmax(share[stretch - 1])]
    worst = stretch[np.argmin(share[stretch - 1])]
    assert overlap_site(chain, 60, 15, 0.1, "most", "displacement") == (
        best, pytest.approx(share[best - 1], rel=1e-9))
    assert overlap_site(chain, 60, 15, 0.1, "least", "displacement")[0] == worst
    assert share[best - 1] > 0.5 > share[worst - 1]  # a localized top mode against none


# -- the chain turned so that the chosen bead is n0 ----------------------------------------------

def test_the_chosen_bead_and_its_neighbours_are_turned_to_n0():
    s = spec_from_dict(small_spec(**{"chain.N": 300, "excitation.overlap": {"within": 20}}))
    n, share = turned_site(s, 1)
    drawn = draw_radii(300, 2.0, 7, 1)
    chain = make_chain(s, 1)
    n0 = 150
    assert s.site == n0 and 130 <= n <= 170
    for j in range(-100, 101):  # the neighbourhood travels with the bead
        assert chain.radii[n0 + j] == drawn[n + j]
    assert chain.radii[0] == drawn[0] and chain.radii[-1] == drawn[-1]  # the walls stay
    np.testing.assert_array_equal(np.sort(chain.radii[1:-1]), np.sort(drawn[1:-1]))
    # the share is that of bead n of the drawn chain, and (far from the turn's seam) of n0 now
    plain = build_chain(drawn, 2.0, HARMONIC)
    assert share == pytest.approx(band_shares(plain, 0.1, np.array([n]), "displacement")[0],
                                  rel=1e-12)
    assert share == pytest.approx(band_shares(chain, 0.1, np.array([n0]), "displacement")[0],
                                  rel=1e-8)
    assert chain.turned == (n, share)


def test_most_and_least_are_recorded_and_differ_as_asked(tmp_path):
    cfg = tmp_path / "s.yaml"
    d = small_spec(**{"chain.N": 400, "excitation.overlap": {"pick": "most", "within": 30},
                      "output.path": str(tmp_path / "most.nc"), "integration.t_max": 10.0})
    import yaml

    cfg.write_text(yaml.safe_dump(d))
    r = CliRunner().invoke(main, ["run", str(cfg), "-j", "1", "-q"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["run", str(cfg), "-j", "1", "-q", "-o", str(tmp_path / "l.nc"),
                                  "--set", "excitation.overlap.pick=least"])
    assert r.exit_code == 0, r.output
    most, least = xr.open_dataset(tmp_path / "most.nc"), xr.open_dataset(tmp_path / "l.nc")
    assert most.attrs["overlap"] == "most" and least.attrs["overlap"] == "least"
    for i in range(3):
        n, share = turned_site(spec_from_dict(d), i)
        assert most["site_drawn"].values[i] == n
        assert most["site_band_share"].values[i] == share
    assert np.all(most["site_band_share"].values > least["site_band_share"].values)


@pytest.mark.parametrize("over, message", [
    ({"excitation.overlap": {"within": 100}, "chain.N": 150},
     "excitation.overlap.within must leave the beads N//2 +- within inside 1..N: at most 74"),
    ({"excitation.overlap": {"within": 75}, "chain.N": 150},  # bead N//2 - 75 = 0: the wall
     "excitation.overlap.within must leave the beads N//2 +- within inside 1..N: at most 74"),
    ({"excitation.overlap": {"within": 9}, "excitation.site": 5}, "give excitation.site or excitation.overlap"),
    ({"excitation.overlap": {"within": 9}, "excitation.kind": "mode", "excitation.mode": 3},
     "excitation.overlap chooses a bead: it needs kind displacement or momentum"),
    ({"excitation.overlap": {"within": 9}, "chain.precompression": False},
     "excitation.overlap: chain.precompression: false (F = 0) has no linear spectrum"),
    ({"excitation.overlap": {"band": 0.0, "within": 9}}, "band"),
    ({"excitation.overlap": {"pick": "some", "within": 9}}, "pick"),
    ({"excitation.energy": 1.0, "excitation.amplitude": 0.5},
     "give excitation.energy or excitation.amplitude, not both"),
])
def test_bad_choices_are_one_line_errors(over, message):
    with pytest.raises(SpecError) as e:
        spec_from_dict(small_spec(**over))
    assert message in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("energy", [-1.0, 0.0])
def test_an_energy_must_be_positive(energy):
    with pytest.raises(SpecError) as e:
        spec_from_dict(energy_spec(**{"excitation.energy": energy}))
    assert "excitation.energy" in str(e.value) and "greater than 0" in str(e.value)


def test_specs_without_the_keys_keep_their_text_and_hash():
    s = spec_from_dict(small_spec())
    ex = s._dump()["excitation"]
    assert ex == {"kind": "displacement", "amplitude": 1.0, "site": None}  # as before the keys
    e = spec_from_dict(energy_spec(**{"excitation.energy": 1.0}))
    assert e._dump()["excitation"] == {"kind": "displacement", "site": None, "energy": 1.0}
    assert spec_from_dict(__import__("yaml").safe_load(e.to_yaml())).physics_hash() == \
        e.physics_hash()


# -- the amplitude of an energy ------------------------------------------------------------------

def test_a_kick_of_energy_e_has_the_closed_form_velocity():
    """H = m'_n0 udot^2 / 2 with m'_n = (R_n / R~)^3, R~ = (1 + alpha) R / 2."""
    s = spec_from_dict(energy_spec(**{"excitation.kind": "momentum", "excitation.energy": 0.7}))
    chain = make_chain(s, 0)
    m = (chain.radii[100] / 1.5) ** 3
    assert solve_amplitude(s, chain) == pytest.approx(math.sqrt(2 * 0.7 / m), rel=1e-14)
    u, p = initial_state(s, chain)
    assert total_energy(chain, u, p) == pytest.approx(0.7, rel=1e-14)


def test_a_harmonic_displacement_of_energy_e_has_the_closed_form_amplitude():
    """The linear chain: H = (K_n0 + K_n0+1) u^2 / 2, K_n = a_n^(2/3) / 4, a_n^2 = 2 r r' / (r +
    r') of the neighbours' normalized radii."""
    s = spec_from_dict(energy_spec(**{"model": "harmonic", "excitation.energy": 0.3}))
    chain = make_chain(s, 0)
    r = chain.radii / 1.5
    K = [(2 * r[i] * r[i + 1] / (r[i] + r[i + 1])) ** (1 / 3) / 4 for i in (99, 100)]
    assert solve_amplitude(s, chain) == pytest.approx(math.sqrt(2 * 0.3 / sum(K)), rel=1e-13)


@pytest.mark.parametrize("model", ["hertz", "fput4", "fput3"])
@pytest.mark.parametrize("kind", ["displacement", "mode"])
def test_the_solved_amplitude_gives_the_energy_under_every_law(model, kind):
    over = {"model": model, "excitation.kind": kind, "excitation.energy": 0.3}
    if kind == "mode":
        over["excitation.mode"] = 150
    s = spec_from_dict(energy_spec(**over))
    chain = make_chain(s, 2)
    a = solve_amplitude(s, chain)
    u, p = initial_state(s, chain)
    assert a > 0 and total_energy(chain, u, p) == pytest.approx(0.3, rel=1e-13)
    assert np.max(u) == pytest.approx(a, rel=1e-15)  # the amplitude is the largest displacement


def test_an_energy_beyond_fput4s_barrier_is_refused_in_one_line():
    s = spec_from_dict(energy_spec(**{"model": "fput4", "excitation.energy": 1e3}))
    with pytest.raises(SpecError) as e:
        solve_amplitude(s, make_chain(s, 0))
    assert str(e.value).startswith("excitation.energy 1000: no amplitude reaches it (the "
                                   "potential turns down at a = ")
    assert "under model fput4; choose a smaller energy or another model" in str(e.value)


def test_the_amplitudes_are_recorded_and_the_label_names_the_energy(tmp_path):
    from granular_cli.analysis.summary import run_label
    import yaml

    d = energy_spec(**{"excitation.energy": 0.5, "output.path": str(tmp_path / "e.nc"),
                      "integration.t_max": 5.0})
    (tmp_path / "e.yaml").write_text(yaml.safe_dump(d))
    r = CliRunner().invoke(main, ["run", str(tmp_path / "e.yaml"), "-j", "1", "-q"])
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(tmp_path / "e.nc")
    s = spec_from_dict(d)
    for i in range(3):
        assert ds["excitation_amplitude"].values[i] == solve_amplitude(s, make_chain(s, i))
    assert "amplitude" not in ds.attrs and ds.attrs["energy"] == 0.5
    assert run_label(ds.attrs) == "Hertz α=2 displacement E=0.5"
    assert ds["energy"].isel(time=0).values == pytest.approx(0.5, rel=1e-6)  # at t = 0.1


def test_the_documented_constants_and_defaults():
    """docs/MODES.md and the user guide state these."""
    import granular_cli.modes as modes
    from granular_cli.spec import OverlapSpec

    assert modes.SHARE_MARGIN == 64 and modes.SHARE_SETTLED == 1e-12
    o = OverlapSpec()
    assert (o.band, o.pick, o.within) == (0.1, "most", 100)


def test_labels_name_the_mode_the_energy_and_the_pick():
    from granular_cli.analysis.summary import run_label

    base = {"model": "hertz", "alpha": 2.0, "precompression": 1}
    assert run_label({**base, "excitation": "mode", "excitation_frequency": 0.3,
                      "energy": 25.0}) == "Hertz α=2 mode ω=0.3 E=25"
    assert run_label({**base, "excitation": "mode", "excitation_mode": 7,
                      "amplitude": 2.0}) == "Hertz α=2 mode k=7 a=2"
    assert run_label({**base, "excitation": "displacement", "amplitude": 0.1,
                      "overlap": "least"}) == "Hertz α=2 u=0.1 least band share"


# -- found by review: the edges of the choice and of the solve ---------------------------------

def test_a_sub_chain_without_a_mode_of_the_band_is_never_taken_as_settled():
    """Homogeneous N = 1000, band 0.001: the one top mode is extended, no sub-chain holds an
    eigenvalue as high, so every sub-chain's shares are 0 and agree; the closed form is not."""
    N = 1000
    chain = build_chain(np.ones(N + 2), 1.0, HARMONIC)
    sites = np.array([500, 501])
    v2 = 2.0 / (N + 1) * np.sin(N * sites * np.pi / (N + 1)) ** 2  # mode k = N alone
    np.testing.assert_allclose(band_shares(chain, 0.001, sites, "momentum"), v2, rtol=1e-9)


def test_equal_shares_are_decided_by_the_distance_to_the_centre():
    """Shares below SHARE_SETTLED are equal: `least` takes the nearest of them to N//2, not
    the smallest by rounding."""
    import granular_cli.modes as modes

    chain = build_chain(draw_radii(2000, 2.0, 1, 2), 2.0, HARMONIC)
    sites = np.arange(1000 - 100, 1000 + 101)
    share = band_shares(chain, 0.1, sites, "displacement")
    zero = sites[share < 0.5 * modes.SHARE_SETTLED]
    # neither the smallest share nor the first of the equal ones is the nearest the centre
    assert zero.size >= 2 and sites[np.argmin(share)] != zero[np.argmin(np.abs(zero - 1000))]
    assert zero[0] != zero[np.argmin(np.abs(zero - 1000))]
    n, s = overlap_site(chain, 1000, 100, 0.1, "least", "displacement")
    assert n == zero[np.argmin(np.abs(zero - 1000))] and s < modes.SHARE_SETTLED


def test_a_modes_file_of_unturned_chains_is_not_taken_for_turned_ones(tmp_path):
    from granular_cli.modes_pipeline import modes_hash

    plain = spec_from_dict(small_spec())
    turned = spec_from_dict(small_spec(**{"excitation.overlap": {"within": 10}}))
    kick = spec_from_dict(small_spec(**{"excitation.overlap": {"within": 10},
                                        "excitation.kind": "momentum"}))
    hashes = {modes_hash(s, False) for s in (plain, turned, kick)}
    assert len(hashes) == 3
    assert modes_hash(spec_from_dict(small_spec(**{"model": "harmonic"})), False) == \
        modes_hash(plain, False)  # the model still does not matter


def test_a_modes_file_of_an_earlier_version_keeps_its_hash():
    """The modes file's identity, written out: the chain section as earlier versions dumped it
    (no chain.beads key where none is given), the seed, the count, the shapes and the format.
    A modes file made before chain.beads existed is found again, not refused as other chains;
    with beads given, they count."""
    import hashlib
    import json

    from granular_cli.modes_pipeline import MODES_FORMAT, modes_hash

    chain = {"N": 200, "alpha": 2.0, "precompression": True, "radius_m": 0.01, "force_N": 1.0,
             "youngs_modulus_Pa": 193e9, "poisson_ratio": 0.3, "density_kg_m3": 8000.0}
    key = {"chain": chain, "seed": 7, "realizations": 3, "shapes": False, "format": MODES_FORMAT}
    by_hand = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()
    assert MODES_FORMAT == 1
    assert modes_hash(spec_from_dict(small_spec()), False) == by_hand
    dimer = spec_from_dict(small_spec(**{"chain.beads": {"kind": "periodic", "pattern": [0, 1],
                                                         "kinds": [{"radius": 1.0},
                                                                   {"radius": 0.5}]}}))
    assert modes_hash(dimer, False) != by_hand


def test_status_of_a_capped_chain_keeps_the_stretch_inside_it():
    from granular_cli.calibration import calibrate

    s = spec_from_dict(small_spec(**{"chain.N": 1000, "excitation.overlap": {"within": 400},
                                     "integration.t_max": 1.0}))
    cal = calibrate(s, 1, min_seconds=0.01, max_beads=300)
    assert cal is not None and s.excitation.overlap.within == 400  # the spec is untouched


def test_an_unreachable_energy_names_the_realization_before_any_work(tmp_path):
    import yaml

    d = energy_spec(**{"model": "fput4", "excitation.energy": 1e3,
                       "output.path": str(tmp_path / "r.nc")})
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(d))
    r = CliRunner().invoke(main, ["run", str(tmp_path / "s.yaml"), "-j", "1", "-q"])
    assert r.exit_code == 2 and not (tmp_path / "r.nc").exists()
    assert "realization 0: excitation.energy 1000: no amplitude reaches it" in r.output
    assert "Traceback" not in r.output


def test_tiny_and_huge_energies():
    """A tiny energy is solved to the rounding of the amplitude (H = E to 1e-14 at E = 1e-20);
    one that needs more than the largest amplitude says so, not that the potential turns."""
    from granular_cli.excite import MAX_AMPLITUDE

    s = spec_from_dict(energy_spec(**{"excitation.energy": 1e-20}))
    chain = make_chain(s, 0)
    u, p = initial_state(s, chain)
    assert total_energy(chain, u, p) == pytest.approx(1e-20, rel=1e-13)
    s = spec_from_dict(energy_spec(**{"model": "harmonic", "excitation.energy": 1e13}))
    with pytest.raises(SpecError) as e:
        solve_amplitude(s, make_chain(s, 0))
    assert f"it needs an amplitude above {MAX_AMPLITUDE:g}" in str(e.value)
    assert "turns down" not in str(e.value)


def test_no_model_advice_for_energies_or_chosen_beads():
    from granular_cli.advice import advice_lines

    for over, why in (({"excitation.energy": 1e-6}, "excitation.energy"),
                      ({"excitation.overlap": {"within": 10}}, "excitation.overlap")):
        d = energy_spec(**over) if "excitation.energy" in over else small_spec(**over)
        lines, warnings = advice_lines(spec_from_dict(d))
        assert lines[0].startswith("model: no measured advice for ") and why in lines[0]
        assert not warnings


@pytest.mark.parametrize("args, what", [
    (["--set", "excitation.amplitude=[1"], "--set excitation.amplitude=[1: the value '[1' is "
                                           "not YAML"),
    (["--point", "amplitude=[1"], "--point amplitude=[1: the value '[1' is not YAML"),
])
def test_a_value_that_is_not_yaml_is_one_line(args, what, tmp_path):
    import yaml

    d = small_spec(**{"output.path": str(tmp_path / "sweep")})
    d["sweep"] = {"excitation.amplitude": [0.1, 1.0]}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(d))
    r = CliRunner().invoke(main, ["status", str(tmp_path / "s.yaml"), "--no-calibrate", *args])
    assert r.exit_code == 2 and what in r.output and "Traceback" not in r.output


@pytest.mark.parametrize("over", [{}, {"excitation.kind": "momentum"},
                                  {"excitation.kind": "mode", "excitation.mode": 4}])
def test_the_amplitude_is_solved_once_a_realization_and_recorded_exactly(monkeypatch, over):
    from granular_cli.ensemble.realization import Attempt
    from granular_cli.observe import make_schedule
    from granular_cli.physics import excite

    s = spec_from_dict(energy_spec(**{"excitation.energy": 0.5, "integration.t_max": 1.0,
                                      **over}))
    expected = solve_amplitude(s, make_chain(s, 1))
    calls = []
    solve = excite.amplitude_for_energy
    monkeypatch.setattr(excite, "amplitude_for_energy",
                        lambda *a, **k: calls.append(a[0]) or solve(*a, **k))
    attempt = Attempt(s, 1, make_schedule(s, s.integration.dt))
    assert calls == [s.excitation.kind] * (2 if s.excitation.kind == "momentum" else 1)
    assert float(attempt.out["excitation_amplitude"]) == expected  # bit for bit
