"""Kinds of chain (chain.beads, docs/MODEL.md §8) against results worked out by hand: Hertz's
law for two materials, the paper's disorder split into masses and contacts, a dimer's band
edges, a light impurity's localized mode, a taper, a file of beads; today's chain unchanged;
and every bad input in one line."""

import math

import numpy as np
import pytest
import xarray as xr
import yaml
from click.testing import CliRunner

from conftest import small_spec
from granular_cli import SpecError, run, spec_from_dict
from granular_cli.cli import main
from granular_cli.physics.initial import make_chain
from granular_cli.physics.modes import eigenpairs

STEEL = {"radius": 1.0}  # the chain's own: E = 193 GPa, nu = 0.3, rho = 8000 kg/m^3
ALUMINIUM = {"radius": 1.0, "density_kg_m3": 2700.0, "youngs_modulus_Pa": 70.0e9,
             "poisson_ratio": 0.33}


def spec(beads, **over):
    return spec_from_dict(small_spec(**{"chain.beads": beads, **over}))


def test_a_steel_aluminium_contact_is_hertz_for_two_materials():
    """1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 against E~* = E/(2(1 - nu^2)) of two steel beads,
    R* = R/2 for two beads of radius R = R~ (a periodic chain refers to radius_m): the
    contact's a_n = E*/E~*, its constants A' = a/6, delta' = a^(-2/3), K' = a^(2/3)/4; masses
    rho/rho_steel."""
    c = make_chain(spec({"kind": "periodic", "pattern": [0, 1], "kinds": [STEEL, ALUMINIUM]},
                        **{"chain.N": 6}), 0)
    e_steel = (1 - 0.3 ** 2) / 193e9
    e_al = (1 - 0.33 ** 2) / 70e9
    a = (1 / (e_steel + e_al)) / (193e9 / (2 * (1 - 0.3 ** 2)))  # 0.54056
    assert a == pytest.approx(0.5405582, rel=1e-6)
    np.testing.assert_allclose(c.A[1:], [1 / 6] + [a / 6] * 6, rtol=1e-13)  # wall-steel, then steel-Al
    np.testing.assert_allclose(c.delta[2], a ** (-2 / 3), rtol=1e-13)
    np.testing.assert_allclose(c.K[2], a ** (2 / 3) / 4, rtol=1e-13)
    np.testing.assert_allclose(1 / c.invm[1:-1], [1, 2700 / 8000] * 3, rtol=1e-14)
    assert c.invm[0] == c.invm[-1] == 0.0  # fixed walls


def test_the_paper_s_disorder_splits_into_masses_and_contacts():
    """masses: m'_n = r_n^3 of the radii today's chain draws, every contact a mean one (a = 1);
    contacts: today's contacts, every mass 1 (the mean bead's)."""
    base = make_chain(spec_from_dict(small_spec()), 2)
    r = base.radii / 1.5  # R_n / R~, R~ = (alpha + 1) R / 2
    m = make_chain(spec({"kind": "masses"}), 2)
    np.testing.assert_allclose(1 / m.invm[1:-1], r[1:-1] ** 3, rtol=1e-14)
    np.testing.assert_allclose(m.A[1:], 1 / 6, rtol=1e-15)
    np.testing.assert_allclose(m.radii, 1.5)  # every bead of the mean radius
    c = make_chain(spec({"kind": "contacts"}), 2)
    np.testing.assert_array_equal(c.A, base.A)
    np.testing.assert_array_equal(c.radii, base.radii)
    np.testing.assert_allclose(c.invm[1:-1], 1.0)
    assert m.hash != c.hash != base.hash  # three chains, three identities
    # the spread of its own
    m3 = make_chain(spec({"kind": "masses", "alpha": 3.0}), 2)
    assert 1 / m3.invm[1:-1].max() >= (1 / 2) ** 3 and 1 / m3.invm[1:-1].min() <= 1.5 ** 3


def test_beads_kind_radii_is_today_s_chain_bit_for_bit(tmp_path):
    a = run(spec_from_dict(small_spec()), output=tmp_path / "a.nc", n_jobs=1,
            progress=False).path
    b = run(spec({"kind": "radii"}), output=tmp_path / "b.nc", n_jobs=1, progress=False).path
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        assert set(x.variables) == set(y.variables) and "mass" not in x
        for v in x.variables:
            np.testing.assert_array_equal(x[v].values, y[v].values, err_msg=v)
        assert x.attrs["spec"] == y.attrs["spec"] and x.attrs["spec_hash"] == y.attrs["spec_hash"]


def test_a_dimer_has_its_band_edges_and_one_surface_mode_in_the_gap():
    """The steel/aluminium dimer, harmonic: acoustic top sqrt(2K/m_h), optical bottom
    sqrt(2K/m_l), optical top sqrt(2K (1/m_l + 1/m_h)) (K of the steel-aluminium contact);
    the stiffer steel-wall contact at bead 1 holds one mode in the gap, at that end."""
    N = 400
    c = make_chain(spec({"kind": "periodic", "pattern": [0, 1], "kinds": [STEEL, ALUMINIUM]},
                        **{"model": "harmonic", "chain.N": N}), 0)
    w, V = eigenpairs(c, 1, N)
    K, mh, ml = c.K[2], 1.0, 2700 / 8000
    top_a, bottom_o, top_o = (math.sqrt(2 * K / mh), math.sqrt(2 * K / ml),
                              math.sqrt(2 * K * (1 / ml + 1 / mh)))
    gap = np.flatnonzero((w > top_a) & (w < bottom_o))
    assert gap.size == 1 and gap[0] == N // 2 - 1  # taken from the acoustic band
    g = gap[0]
    assert w[g - 1] == pytest.approx(top_a, rel=2e-4) and w[g - 1] < top_a
    assert w[g + 1] == pytest.approx(bottom_o, rel=2e-4) and w[g + 1] > bottom_o
    assert w[-1] == pytest.approx(top_o, rel=2e-4) and w[-1] < top_o
    assert np.argmax(np.abs(V[:, g])) < 5  # at bead 1's end


def test_a_light_impurity_has_its_localized_mode_and_decay():
    """A homogeneous harmonic steel chain (K = 1/4, m = 1) with bead n0 of half the density
    (its contacts unchanged): above the band top sqrt(4K/m) = 1 one mode at
    omega^2 = 4 K m / (m' (2m - m')) = 4/3, u_n ∝ (-1)^n e^(-kappa |n - n0|) with
    e^(-kappa) = m' / (2m - m') = 1/3 (cosh kappa = m omega^2 / (2K) - 1 = 5/3)."""
    N, n0 = 201, 101
    light = {"radius": 1.0, "density_kg_m3": 4000.0}
    c = make_chain(spec({"kind": "periodic", "pattern": [0], "kinds": [STEEL, light],
                         "defects": [{"site": n0, "kind": 1}]},
                        **{"model": "harmonic", "chain.N": N}), 0)
    assert 1 / c.invm[n0] == 0.5 and np.allclose(c.K[1:], 0.25, rtol=1e-14)
    w, V = eigenpairs(c, 1, N)
    assert w[-1] == pytest.approx(math.sqrt(4 / 3), rel=1e-12)
    assert w[-2] < 1.0  # the rest in the band
    v = V[:, -1] * np.sqrt(c.invm[1:-1])  # displacements u = M^(-1/2) times the eigenvector
    ratios = v[n0:n0 + 5] / v[n0 - 1:n0 + 4]  # beads n0+1..n0+5 over n0..n0+4 (0-based)
    np.testing.assert_allclose(ratios, -1 / 3, rtol=1e-9)
    assert math.cosh(math.log(3.0)) == pytest.approx(1 * (4 / 3) / (2 * 0.25) - 1)


def test_a_tapered_chain_and_a_random_one():
    c = make_chain(spec({"kind": "tapered", "taper": 0.01}, **{"chain.N": 50}), 0)
    np.testing.assert_allclose(c.radii[1:-1], 0.99 ** np.arange(50), rtol=1e-14)
    assert c.radii[0] == c.radii[-1] == 1.0  # the walls: the chain's own radius
    r = spec({"kind": "random", "kinds": [STEEL, ALUMINIUM], "fractions": [0.7, 0.3]},
             **{"chain.N": 4000})
    light = [np.mean(1 / make_chain(r, i).invm[1:-1] < 1) for i in range(3)]
    assert all(0.27 < f < 0.33 for f in light), light  # 30 % aluminium, +- 3 sigma
    first, again = make_chain(r, 1), make_chain(r, 1)
    np.testing.assert_array_equal(first.invm, again.invm)  # from (seed, i) alone
    assert not np.array_equal(first.invm, make_chain(r, 2).invm)


def test_a_file_of_beads_is_read_with_the_chain_s_own_material_by_default(tmp_path):
    f = tmp_path / "beads.csv"
    f.write_text("radius_m, density_kg_m3\n0.01\n0.02, 2000\n# a comment\n\n0.01, , \n"
                 .replace(", , ", ""))
    c = make_chain(spec({"kind": "file", "path": str(f)}, **{"chain.N": 3}), 0)
    np.testing.assert_allclose(c.radii[1:-1], [1.0, 2.0, 1.0])
    np.testing.assert_allclose(1 / c.invm[1:-1], [1.0, 8 * 2000 / 8000, 1.0], rtol=1e-14)
    # contact 2 joins radii R and 2R of one modulus: a = sqrt(2 R*/R~), R* = 2/3 R
    assert c.A[2] * 6 == pytest.approx(math.sqrt(4 / 3), rel=1e-14)
    s = spec({"kind": "file", "path": str(f)}, **{"chain.N": 3})
    h = s.physics_hash()
    f.write_text("0.01\n0.03\n0.01\n")
    assert spec({"kind": "file", "path": str(f)}, **{"chain.N": 3}).physics_hash() != h


def test_an_unused_spread_is_warned_of(tmp_path):
    """chain.alpha is the spread of the kinds that draw radii (radii, masses, contacts): another
    value than the default (2.0, pinned against the guide in test_docs) where the kind draws
    none is accepted (such specs are in run files and read again) and warned of before a run,
    in one line; the spread kinds take it."""
    from granular_cli import run

    periodic = {"kind": "periodic", "kinds": [STEEL], "pattern": [0]}
    assert spec(periodic).chain.alpha == 2.0 and spec(periodic).chain.unused() == []
    for kind in ("masses", "contacts"):
        s = spec({"kind": kind}, **{"chain.alpha": 3.0})
        assert s.chain.spread == 3.0 and s.chain.unused() == [], kind
    for alpha in (1.5, 3.0):
        s = spec(periodic, **{"chain.alpha": alpha})
        assert s.chain.unused() == [
            f"chain.alpha = {alpha:g} is not used: it is the spread of radii drawn in [R, alpha R] "
            f"(chain.beads.kind radii or masses or contacts), and kind periodic draws none; "
            f"remove it"]
    warned = []
    run(spec(periodic, **{"chain.alpha": 3.0, "chain.N": 20, "integration.t_max": 2.0,
                          "ensemble.realizations": 1}),
        output=tmp_path / "p.nc", n_jobs=1, progress=False, warn=warned.append)
    assert sum(w.startswith("chain.alpha = 3 is not used") for w in warned) == 1, warned


@pytest.mark.parametrize("beads, over, message", [
    ({"kind": "dimer"}, {}, "chain.beads.kind"),
    ({"kind": "periodic", "kinds": [STEEL], "pattern": [0, 1]}, {},
     "chain.beads.pattern[1] = 1 has no bead kind (kinds: 0..0)"),
    ({"kind": "periodic", "kinds": [STEEL]}, {}, "chain.beads.kind periodic needs "
                                                 "chain.beads.pattern"),
    ({"kind": "random", "kinds": [STEEL, ALUMINIUM], "fractions": [0.7, 0.2]}, {},
     "chain.beads.fractions sum to 0.9, not 1"),
    ({"kind": "random", "kinds": [STEEL, ALUMINIUM], "fractions": [1.0]}, {},
     "chain.beads.fractions has 1 entries for 2 bead kinds"),
    ({"kind": "tapered", "taper": 0.01, "pattern": [0]}, {},
     "chain.beads.pattern is a key of kind periodic (got kind tapered)"),
    ({"kind": "periodic", "alpha": 2.0, "kinds": [STEEL], "pattern": [0]}, {},
     "chain.beads.alpha is a key of kind radii or masses or contacts"),
    ({"kind": "masses", "defects": [{"site": 3, "kind": 0}], "kinds": [STEEL]}, {},
     "chain.beads.defects replace beads by kinds of their own material; kind masses has none"),
    ({"kind": "periodic", "kinds": [STEEL], "pattern": [0], "defects": [{"site": 300,
                                                                          "kind": 0}]}, {},
     "chain.beads.defects[0].site must be in 1..N = 1..200 (got 300)"),
    ({"kind": "radii", "defects": [{"site": 3, "kind": 0}]}, {},
     "chain.beads.defects[0].kind = 0 has no bead kind (kinds: none given)"),
    ({"kind": "file", "path": "/nonexistent/beads.csv"}, {},
     "chain.beads.path '/nonexistent/beads.csv' cannot be read"),
    ({"kind": "periodic", "kinds": [{"radus": 1.0}], "pattern": [0]}, {},
     "unknown key 'chain.beads.kinds.0.radus' (allowed here: radius, density_kg_m3, "
     "youngs_modulus_Pa, poisson_ratio)"),
    ({"kind": "periodic", "kinds": [STEEL], "pattern": [0]},
     {"excitation.overlap": {"within": 9}},
     "excitation.overlap turns a chain drawn as radii; chain.beads.kind periodic"),
])
def test_bad_beads_are_one_line_naming_the_key(beads, over, message):
    with pytest.raises(SpecError) as e:
        spec(beads, **over)
    line = str(e.value)
    assert message in line and "\n" not in line, line
    assert not line.startswith(("chain: chain.", "chain.beads: chain.beads")), line  # once


def test_an_empty_field_of_a_bead_file_is_the_chain_s_own_and_any_header_is_skipped(tmp_path):
    from granular_cli.interface.chain_spec import read_bead_file

    f = tmp_path / "b.csv"
    f.write_text("radius, rho, E, nu\n0.01,,70e9,0.33\n0.02 2000\n")
    assert read_bead_file(str(f)) == [(0.01, None, 70e9, 0.33), (0.02, 2000.0, None, None)]
    c = make_chain(spec({"kind": "file", "path": str(f)}, **{"chain.N": 2}), 0)
    np.testing.assert_allclose(1 / c.invm[1:-1], [1.0, 8 * 2000 / 8000], rtol=1e-14)


def test_a_file_with_a_bad_row_or_count_is_one_line(tmp_path):
    f = tmp_path / "b.csv"
    f.write_text("0.01\n0.01\nabc\n")
    with pytest.raises(SpecError, match=r"line 3 \(bead 3\): not numbers"):
        spec({"kind": "file", "path": str(f)}, **{"chain.N": 3})
    f.write_text("radius_m\n# a comment\n0.01\n0.01\nabc\n")  # the header and comment count
    with pytest.raises(SpecError, match=r"line 5 \(bead 3\): not numbers"):  # as lines only
        spec({"kind": "file", "path": str(f)}, **{"chain.N": 3})
    f.write_text("0.01\n0.01\n")
    with pytest.raises(SpecError, match=r"has 2 bead rows for chain.N = 3"):
        spec({"kind": "file", "path": str(f)}, **{"chain.N": 3})
    f.write_text("0.01\n-0.01\n0.01\n")
    with pytest.raises(SpecError, match=r"line 2 \(bead 2\): radius, density and modulus must be > 0"):
        spec({"kind": "file", "path": str(f)}, **{"chain.N": 3})


def test_a_run_of_a_dimer_records_its_masses_and_contacts(tmp_path):
    d = small_spec(**{"model": "harmonic", "chain.N": 60, "ensemble.realizations": 2,
                      "output.path": str(tmp_path / "d.nc"),
                      "chain.beads": {"kind": "periodic", "pattern": [0, 1],
                                      "kinds": [STEEL, ALUMINIUM]}})
    (tmp_path / "d.yaml").write_text(yaml.safe_dump(d))
    res = CliRunner().invoke(main, ["run", str(tmp_path / "d.yaml"), "-j", "1", "-q"])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(tmp_path / "d.nc") as ds:
        c = make_chain(spec_from_dict(d), 1)
        np.testing.assert_array_equal(ds["mass"].values[1, 1:-1], 1 / c.invm[1:-1])
        assert np.isinf(ds["mass"].values[1, [0, -1]]).all()
        np.testing.assert_array_equal(ds["contact_A"].values[1], c.A[1:])
        assert ds.attrs["beads"] == "periodic"
        assert ds["chain_contact"].values.tolist() == list(range(1, 62))


@pytest.mark.parametrize("N", [60, 200])
def test_modes_of_a_dimer_give_its_gap_and_record_its_beads(tmp_path, N):
    """granchain modes on a periodic chain: the file records masses and contacts, and its
    analysis the gap between the acoustic top sqrt(2K/m_h) and the optical bottom
    sqrt(2K/m_l), with the one surface mode in it."""
    from granular_cli.analysis.modes import GAP_SPACING_FACTOR, MIN_BAND_MODES, band_gaps

    from granular_cli.analysis.modes import LOCALIZED_FRACTION

    assert (GAP_SPACING_FACTOR, MIN_BAND_MODES, LOCALIZED_FRACTION) == (8.0, 3, 0.1)
    d = small_spec(**{"model": "harmonic", "chain.N": N, "ensemble.realizations": 2,
                      "chain.beads": {"kind": "periodic", "pattern": [0, 1],
                                      "kinds": [STEEL, ALUMINIUM]}})
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(d))
    out = tmp_path / "m.nc"
    res = CliRunner().invoke(main, ["modes", str(tmp_path / "m.yaml"), "-o", str(out), "-j",
                                    "1", "-q"])
    assert res.exit_code == 0, res.output
    c = make_chain(spec_from_dict(d), 0)
    K, ml = c.K[2], 2700 / 8000
    with xr.open_dataset(out) as ds:
        np.testing.assert_array_equal(ds["contact_A"].values[0], c.A[1:])
        assert ds.attrs["beads"] == "periodic"
    with xr.open_dataset(tmp_path / "m_analysis.nc") as a:
        assert a["gap_low_mean"].size == 1  # one gap: the surface mode is no band
        rel = 3e-3 if N == 60 else 1e-3  # a band's edge approached as (pi / N)^2
        assert float(a["gap_low_mean"][0]) == pytest.approx(math.sqrt(2 * K), rel=rel)
        assert float(a["gap_high_mean"][0]) == pytest.approx(math.sqrt(2 * K / ml), rel=rel)
        assert a["gap_modes"].values.tolist() == [1, 1]
    # either file where a run file or a run's analysis belongs: one line that names what it is
    # and the file or plot to use
    r = CliRunner()
    res = r.invoke(main, ["plot", "-k", "center", str(out), "-o", str(tmp_path / "c.png")])
    assert res.exit_code == 2 and "is a normal modes file, not an analysis file: plot its " \
        f"analysis, {tmp_path / 'm_analysis.nc'}" in res.output, res.output
    res = r.invoke(main, ["analyze", str(out), "-q"])
    assert res.exit_code == 2 and "its analysis, drawn by granchain plot -k spectrum, is " \
        f"{tmp_path / 'm_analysis.nc'}" in res.output, res.output
    res = r.invoke(main, ["analyze", str(tmp_path / "m_analysis.nc"), "-q"])
    assert res.exit_code == 2 and f"is the analysis of the normal modes file {out}" in \
        res.output, res.output
    # band_gaps by hand: bands [1, 1.1, 1.2], [3.3, 3.4, 3.5] (spacings 0.1, the median), a
    # lone 2.2 between them (1.0 and 1.1 from its neighbours: over 8 medians)
    assert band_gaps(np.array([1.0, 1.1, 1.2, 2.2, 3.3, 3.4, 3.5])) == ([(1.2, 3.3)], 1)
    assert band_gaps(np.array([1.0, 1.1, 1.2, 1.3, 1.4])) == ([], 0)  # one band, no gap
    # a localized mode (P < 0.1 N) beside a band's edge is set aside: 1.3 next to 1.2 (a
    # spacing no larger than the band's) is a gap mode, not the band's top
    w = np.array([1.0, 1.1, 1.2, 1.3, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8])
    P = np.array([7.0, 7.0, 7.0, 0.5, 7.0, 7.0, 7.0, 7.0, 7.0, 7.0])
    assert band_gaps(w) == ([(1.3, 3.3)], 0) and band_gaps(w, P) == ([(1.2, 3.3)], 1)
