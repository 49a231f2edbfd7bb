"""The worked examples of docs/DESIGN.md work as written: a new observable is one module, a
kind of chain is one module (the dimer's bands)."""

import numpy as np
import pytest
import xarray as xr

from conftest import small_spec
from granular_cli import analysis, observe, run, spec_from_dict
from granular_cli.analysis.numerics import var_attrs
from granular_cli.observe import Observable, Variable


class MaxShare(Observable):
    name = "max_share"
    schedule = "samples"

    def variables(self, spec):
        return (Variable("max_share", ("realization", "time"), "1",
                         "largest bead energy share max_n h_n"),)

    def shapes(self, spec, sched):
        return {"max_share": (sched.samples.size,)}

    def record(self, obs, out, j):
        out["max_share"][j] = obs.E.max() / obs.moments[0]

    @property
    def reducers(self):
        return (reduce_max_share,)


def reduce_max_share(ctx):
    v = ctx.ds["max_share"].values.mean(axis=0)
    return {"max_share_mean": (("time",), v, var_attrs("<max_n h_n>"))}, {}, {}


def test_a_new_observable_is_one_module_written_checkpointed_and_reduced(tmp_path, monkeypatch):
    monkeypatch.setattr(observe, "ROWS", (*observe.ROWS, MaxShare()))  # one new entry
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4}))
    out = run(spec, output=tmp_path / "r.nc", n_jobs=1, progress=False).path
    with xr.open_dataset(out) as ds:
        assert ds["max_share"].attrs["long_name"] == "largest bead energy share max_n h_n"
        h_max = ds["max_share"].values
        P = ds["participation"].values
        # sum h_n^2 <= max h_n * sum h_n = max h_n, so P >= 1 / max h_n; h_n0(0) is all of it
        assert np.all(P * h_max >= 1 - 1e-12)
        assert np.all(h_max >= ds["center_energy"].values - 1e-15)
        assert np.all(h_max <= 1 + 1e-15)
        a = analysis.analyze(ds, analysis.AnalysisParams(n_bootstrap=0))
    np.testing.assert_array_equal(a["max_share_mean"].values, h_max.mean(axis=0))


def test_the_user_guide_layout_lists_every_module_and_script():
    from pathlib import Path
    root = Path(__file__).parent.parent
    text = (root / "docs" / "USER_GUIDE.md").read_text()
    start = text.index("\n## Layout\n")
    layout = text[start:text.index("\n## ", start + 1)]
    pkg = root / "granular_cli"
    modules = [p.name for p in pkg.glob("*.py") if not p.name.startswith("_")]
    modules += [f"{p.name}/" for p in pkg.iterdir() if (p / "__init__.py").exists()]
    for layer in ("interface", "physics", "numerics", "ensemble", "estimates"):  # each module
        modules += [p.name for p in (pkg / layer).glob("*.py") if p.name != "__init__.py"]
        modules += [f"{p.name}/" for p in (pkg / layer).iterdir() if (p / "__init__.py").exists()]
    scripts = [p.name for p in (root / "scripts").iterdir() if p.suffix in (".py", ".sh")]
    missing = [m for m in modules + scripts if m not in layout]
    assert not missing, f"not in the user guide's layout: {missing}"


# -- the worked example of an integrator: velocity Verlet, kick-drift-kick -----------------------

def test_a_new_integrator_is_one_row_of_its_table():
    from granular_cli.initial import initial_state, make_chain
    from granular_cli.integrators import DRIFT, KICK, Method
    from granular_cli.measures import total_energy
    from granular_cli.stability import step_matrix
    from granular_cli.stepper import Stepper

    bab2 = Method("BAB2", 2, (KICK, DRIFT, KICK), (0.5, 1.0, 0.5), "velocity Verlet")
    spec = spec_from_dict(small_spec(**{"model": "harmonic", "chain.N": 60,
                                        "excitation.kind": "momentum"}))
    chain = make_chain(spec, 0)

    def error(dt, window):
        u, p = initial_state(spec, chain)
        E0 = total_energy(chain, u, p)
        st = Stepper(chain, bab2, dt, window=window, start=spec.site if window else None)
        st.advance(u, p, int(round(20.0 / dt)))
        return abs(total_energy(chain, u, p) - E0) / E0, u.copy()

    (e1, u1), (e2, _) = error(0.1, False), error(0.05, False)
    assert 3.5 < e1 / e2 < 4.5  # second order: the error falls as dt^2
    assert np.array_equal(error(0.1, True)[1], u1)  # the window changes no bit
    # the linear stability limit of kick-drift-kick is x = omega dt = 2, as for ABA2:
    # trace/2 of its one-step matrix is 1 - x^2/2 (derived by hand)
    for x in (0.5, 1.9, 2.1):
        assert np.isclose(np.trace(step_matrix(bab2, x)) / 2, 1 - x * x / 2)


# -- the worked example of a plot kind -----------------------------------------------------------

def test_a_new_plot_kind_is_one_function_and_one_entry(tmp_path, monkeypatch):
    from granular_cli import plots
    from granular_cli.plots.base import _timeseries

    def plot_max_share(analyses):
        return _timeseries(analyses, "time", "max_share_mean",
                           ylabel=r"$\langle \max_n h_n \rangle$", logy=True)[0]

    monkeypatch.setattr(observe, "ROWS", (*observe.ROWS, MaxShare()))
    monkeypatch.setitem(plots.KINDS, "max_share", plots._styled(plot_max_share))
    spec = spec_from_dict(small_spec(**{"ensemble.realizations": 4}))
    out = run(spec, output=tmp_path / "r.nc", n_jobs=1, progress=False).path
    with xr.open_dataset(out) as ds:
        a = analysis.analyze(ds, analysis.AnalysisParams(n_bootstrap=0))
    png = plots.plot([a], "max_share", tmp_path / "max_share.png", dpi=50)
    assert png.stat().st_size > 0
    fig = plot_max_share([a])
    line = fig.axes[0].lines[0]
    np.testing.assert_allclose(line.get_ydata(), a["max_share_mean"].values)


# -- the worked example of a kind of chain: a dimer --------------------------------------------

def _design_block(heading: str, until: str) -> dict:
    from pathlib import Path
    import re

    text = (Path(__file__).parent.parent / "docs" / "DESIGN.md").read_text()
    section = text[text.index(heading):text.index(until)]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    scope: dict = {}
    for block in blocks:  # every block of the section, as written, in one namespace
        exec(compile(block, "DESIGN.md", "exec"), scope)
    return scope


def test_a_new_kind_of_chain_as_written_has_the_dimers_bands():
    """DESIGN.md's dimer, assembled with the harmonic law: its frequencies fill the acoustic
    band up to sqrt(2K/m_h), a gap, and the optical band from sqrt(2K/m_l) to
    sqrt(2K (1/m_l + 1/m_h)) (K = K' = 1/4, m_l = 1, m_h = 3), to O(1/N) with fixed walls; the
    chain runs under the stepper, conserving its energy."""
    from granular_cli.numerics.measures import total_energy
    from granular_cli.numerics.stepper import Stepper
    from granular_cli.physics import laws
    from granular_cli.physics.assemble import assemble
    from granular_cli.physics.modes import frequencies

    kind = _design_block("## Kinds of chain and boundaries", "## Add an engine")
    N, ratio, K = 400, 3.0, 0.25
    chain = assemble(kind["draw"](N, ratio, 1, 0), laws.law("harmonic").form)
    assert np.all(chain.K[1:] == K) and np.all(chain.masses[1::2] == ratio)
    w = frequencies(chain)
    acoustic_top, optical_bottom = np.sqrt(2 * K / ratio), np.sqrt(2 * K / 1.0)
    optical_top = np.sqrt(2 * K * (1.0 + 1.0 / ratio))
    gap = w[(w > acoustic_top + 1e-9) & (w < optical_bottom - 1e-9)]
    assert gap.size == 0  # N even, light bead first: no end mode in the gap
    assert w[N // 2 - 1] == pytest.approx(acoustic_top, rel=1e-4) and w[N // 2 - 1] < acoustic_top
    assert w[N // 2] == pytest.approx(optical_bottom, rel=1e-4) and w[N // 2] > optical_bottom
    assert w[-1] == pytest.approx(optical_top, rel=1e-4) and w[-1] < optical_top
    assert np.sum(w < acoustic_top * (1 + 1e-9)) == N // 2
    u, p = np.zeros(N + 2), np.zeros(N + 2)
    p[N // 2] = 0.1
    E0 = total_energy(chain, u, p)
    st = Stepper(chain, "ABA864", 0.1, window=True, start=N // 2)
    st.advance(u, p, 500)
    assert abs(total_energy(chain, u, p) / E0 - 1) < 1e-8


# -- the worked example of a boundary: pistons ---------------------------------------------------

def test_a_new_boundary_as_written_frees_the_ends():
    """DESIGN.md's pistons on a homogeneous chain (alpha = 1: every m' = 1, K' = 1/4): the
    harmonic chain is free at both ends, omega_k = 2 sqrt(K/m) sin(k pi / 2N), k = 0..N-1 (by
    hand; fixed walls would give sin(k pi / 2(N+1)), k = 1..N); under Hertz with F > 0 the
    chain at rest stays exactly at rest, and a kick's energy is conserved to the method's
    order while it reaches the free ends."""
    from granular_cli.numerics.measures import total_energy
    from granular_cli.numerics.stepper import Stepper
    from granular_cli.physics import laws
    from granular_cli.physics.assemble import assemble
    from granular_cli.physics.beads.radii import draw
    from granular_cli.physics.modes import frequencies

    Pistons = _design_block("## Kinds of chain and boundaries", "## Add an engine")["Pistons"]
    N, K = 60, 0.25
    beads = draw(N, 1.0, 1, 0)  # alpha = 1: the homogeneous chain
    free = assemble(beads, laws.law("harmonic").form, Pistons())
    k = np.arange(N)
    np.testing.assert_allclose(frequencies(free), 2 * np.sqrt(K) * np.sin(k * np.pi / (2 * N)),
                               atol=1e-12)
    fixed = assemble(beads, laws.law("harmonic").form)
    np.testing.assert_allclose(frequencies(fixed), 2 * np.sqrt(K) * np.sin(
        np.arange(1, N + 1) * np.pi / (2 * (N + 1))), atol=1e-12)
    hertz = assemble(beads, laws.law("hertz").form, Pistons())
    u, p = np.zeros(N + 2), np.zeros(N + 2)
    st = Stepper(hertz, "ABA864", 0.1)
    st.advance(u, p, 100)
    assert not np.any(u) and not np.any(p)  # at rest, exactly
    p[N // 2] = 0.3
    E0 = total_energy(hertz, u, p)
    st.advance(u, p, 2000)  # t = 200: the pulse has reached both ends (speed ~1 site / unit)
    assert abs(total_energy(hertz, u, p) / E0 - 1) < 1e-6
    assert abs(u[1]) > 1e-3 and abs(u[N]) > 1e-3  # the free ends moved
