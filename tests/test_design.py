"""The worked examples of docs/DESIGN.md work as written: the integrator, observable, analysis
and plot kind applied to a copy of the package and run through its CLI; the integrator's row
(its order, stability limit, window), a kind of chain (the dimer's bands) and a boundary from the
blocks as written (the engine's block: tests/test_engines.py)."""

import os

import numpy as np
import pytest
import xarray as xr

from conftest import small_spec
from granular_cli import spec_from_dict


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
    from granular_cli.numerics.methods import DRIFT, KICK, Method
    from granular_cli.measures import total_energy
    from granular_cli.stability import step_matrix
    from granular_cli.stepper import Stepper

    import re
    from pathlib import Path

    text = (Path(__file__).parent.parent / "docs" / "DESIGN.md").read_text()
    row = re.search(r'# methods.py, in _TABLE\n"BAB2": (Method\(.*\)),\n', text).group(1)
    bab2 = eval(row, {"Method": Method, "KICK": KICK, "DRIFT": DRIFT})  # the row as written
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


# -- every recipe as written, in a copy of the package -------------------------------------------

def _resolve(pkg, name: str):
    """A recipe's file: a path under the package, or a bare module name found once in it."""
    p = pkg / name
    if p.exists() or "/" in name:
        return p
    hits = [q for q in pkg.rglob(name) if "__pycache__" not in q.parts]
    assert len(hits) == 1, (name, hits)
    return hits[0]


def _close(text: str, start: int) -> int:
    """The index of the bracket closing the one at text[start]."""
    pairs, depth = {"(": ")", "{": "}", "[": "]"}, 0
    opening = text[start]
    for k in range(start, len(text)):
        if text[k] == opening:
            depth += 1
        elif text[k] == pairs[opening]:
            depth -= 1
            if depth == 0:
                return k
    raise AssertionError(f"no closing bracket for {opening}")


def _add_to(text: str, name: str, items: str) -> str:
    """``items`` added at the end of the tuple or dict assigned to ``name`` at module level."""
    import re

    m = re.search(rf"^{re.escape(name)}(?:: [^=]+)? = ([({{])", text, re.M)
    assert m, f"no {name} = (...) or {{...}} to add to"
    end = _close(text, m.start(1))
    body = text[m.start(1) + 1:end].rstrip()
    sep = "" if body.endswith(",") or not body else ","
    return text[:m.start(1) + 1] + body + sep + " " + items.strip().rstrip(",") + text[end:]


def _apply(pkg, block: str) -> None:
    """Apply one DESIGN.md block to the package copy ``pkg``: a ``# FILE`` line starts a
    segment for FILE (made if new); ``# FILE, in NAME`` adds the segment's entries to the
    tuple or dict NAME; ``# FILE, in FUNCTION, before its last branch`` puts the lines before
    the last statement of FUNCTION's body (its final else or return); in a plain segment ``NAME = (..., X)`` and ``NAME = {..., K: V}`` add
    to NAME, import lines go after the module's imports, everything else at its end."""
    import re

    segments, current = [], None
    for line in block.splitlines():
        m = re.match(r"# ([\w/]+\.py)(?:, in (\w+))?(, before its last branch)?"
                     r"(?: \(a new module\))?$", line)
        if m:
            current = [m.group(1), (m.group(2), bool(m.group(3))), []]
            segments.append(current)
        elif current is not None:
            current[2].append(line)
    assert segments, "a recipe block names the file it goes in"
    for name, (into, branch), lines in segments:
        path = _resolve(pkg, name)
        text = path.read_text() if path.exists() else ""
        code = "\n".join(lines).strip("\n")
        if branch:
            text = _before_last_branch(text, into, code)
        elif into:
            text = _add_to(text, into, code)
        else:
            rest = []
            for stmt in re.split(r"\n(?=\S)", code):
                m = re.match(r"(\w+) = [({]\.\.\., (.*)[)}]$", stmt, re.S)
                if m:
                    text = _add_to(text, m.group(1), m.group(2))
                elif stmt.startswith(("from ", "import ")) and text:
                    tops = list(re.finditer(r"^(?:from \S+ import (?:\([^)]*\)|.*)|import .*)$",
                                            text, re.M))
                    at = tops[-1].end() if tops else 0
                    text = text[:at] + "\n" + stmt + text[at:]
                else:
                    rest.append(stmt)
            if rest:
                text = text.rstrip("\n") + "\n\n\n" + "\n".join(rest) + "\n"
        path.write_text(text)


RECIPES = ("## Add an integrator", "## Add a contact law", "## Add an observable",
           "## Add an analysis", "## Add a plot kind")


def test_the_recipes_run_as_written_in_a_copy_of_the_package(tmp_path):
    """DESIGN.md's integrator, observable (with a spec section), analysis and plot kind,
    applied as written to a copy of the package: the CLI then runs a spec that names the new
    method and asks for the new section, analyzes the run and draws the new kind."""
    import re
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    import yaml

    root = Path(__file__).parent.parent
    text = (root / "docs" / "DESIGN.md").read_text()
    pkg = tmp_path / "copy" / "granular_cli"
    shutil.copytree(root / "granular_cli", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for heading in RECIPES:
        start = text.index(heading)
        section = text[start:text.index("\n## ", start + 1)]
        blocks = re.findall(r"```python\n(.*?)```", section, re.S)
        assert blocks, heading
        for block in blocks:
            _apply(pkg, block)
    spec = small_spec(**{"model": "harmonic", "chain.N": 60, "ensemble.realizations": 3,
                         "integration.method": "BAB2", "integration.t_max": 20.0,
                         "output.path": str(tmp_path / "r.nc"),
                         "observe": {"max_share": {}}})
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec))
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "copy"),
           "GRANCHAIN_CACHE_DIR": str(tmp_path / "cache")}
    cli = [sys.executable, "-m", "granular_cli.cli"]
    for args in (["run", str(tmp_path / "s.yaml"), "-j", "1", "-q"],
                 ["analyze", str(tmp_path / "r.nc"), "--bootstrap", "0", "-q"],
                 ["plot", str(tmp_path / "r_analysis.nc"), "-k", "max_share", "-o",
                  str(tmp_path / "m.png"), "--dpi", "50"]):
        done = subprocess.run(cli + args, cwd=tmp_path, env=env, capture_output=True, text=True)
        assert done.returncode == 0, (args[0], done.stdout, done.stderr)
    with xr.open_dataset(tmp_path / "r.nc") as ds, \
            xr.open_dataset(tmp_path / "r_analysis.nc") as a:
        assert ds.attrs["method"] == "BAB2"
        assert yaml.safe_load(ds.attrs["spec"])["observe"]["max_share"] == {}
        h_max, P = ds["max_share"].values, ds["participation"].values
        assert np.all(P * h_max >= 1 - 1e-12) and np.all(h_max <= 1 + 1e-15)
        np.testing.assert_array_equal(a["max_share_mean"].values, h_max.mean(axis=0))
    assert (tmp_path / "m.png").stat().st_size > 0
    # the cubic law: its compiled kernels are the formula, its chain conserves H to the
    # integrator's order (SABA2: the error falls as dt^2), and the lossy law is refused
    check = """
import numpy as np
from granular_cli.numerics import forces
from granular_cli.physics.laws import cubic
K, d = 1.5, 2.0
for x in (0.3, -0.7):
    y = x / d
    assert np.isclose(forces.contact_energy(cubic.CODE, x, 0.0, d, 1 / d, K, 0.0, 0.0),
                      K * x * x / 2 + K * x ** 4 / (4 * d * d), rtol=1e-14, atol=0)
u = np.array([0.0, -0.3, 0.0]); c = np.zeros(3); k = np.zeros(3)
forces._contact_forces_stiffness(cubic.CODE, u, np.zeros(3), np.full(3, 1 / d), np.full(3, K),
                                 np.zeros(3), np.zeros(3), c, k)
assert np.allclose(c[1:], [K * 0.3 * (1 + 0.0225), -K * 0.3 * (1 + 0.0225)], rtol=1e-14)
assert np.allclose(k[1:], K * (1 + 3 * 0.0225), rtol=1e-14)
print("kernels ok")
"""
    done = subprocess.run([sys.executable, "-c", check], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0 and "kernels ok" in done.stdout, done.stderr
    errors = []
    for dt in (0.1, 0.05):
        over = {"model": "cubic", "chain.N": 60, "ensemble.realizations": 1,
                "integration.method": "SABA2", "integration.dt": dt,
                "integration.t_max": 20.0, "excitation.amplitude": 0.5,
                "output.path": str(tmp_path / f"cubic_{dt}.nc")}
        (tmp_path / "c.yaml").write_text(yaml.safe_dump(small_spec(**over)))
        done = subprocess.run(cli + ["run", str(tmp_path / "c.yaml"), "-j", "1", "-q"],
                              cwd=tmp_path, env=env, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        with xr.open_dataset(tmp_path / f"cubic_{dt}.nc") as ds:
            assert ds.attrs["model"] == "cubic"
            errors.append(float(ds["energy_error_max"].max()))
    assert 1e-12 < errors[1] < errors[0] < 1e-2 and 3.0 < errors[0] / errors[1] < 5.0, errors
    (tmp_path / "l.yaml").write_text(yaml.safe_dump(small_spec(model="lossy")))
    done = subprocess.run(cli + ["run", str(tmp_path / "l.yaml"), "-j", "1"], cwd=tmp_path,
                          env=env, capture_output=True, text=True)
    lines = [ln for ln in (done.stdout + done.stderr).splitlines() if ln.strip()]
    assert done.returncode == 2 and len(lines) == 1, lines
    assert "model: 'lossy' does not conserve the energy" in lines[0], lines
    # and the package itself is untouched: no BAB2, no cubic law, no max_share
    from granular_cli.interface.names import METHOD_NAMES, MODEL_NAMES, PLOT_KINDS
    assert "BAB2" not in METHOD_NAMES and "max_share" not in PLOT_KINDS
    assert "cubic" not in MODEL_NAMES


def _before_last_branch(text: str, function: str, lines: str) -> str:
    """``lines`` inserted before the last statement at the body's level of ``function`` (the
    final else, or the final return of an if/elif chain)."""
    import re

    m = re.search(rf"^def {re.escape(function)}\(", text, re.M)
    assert m, f"no function {function}"
    after = text.index("\n", m.end()) + 1  # the line after the def's
    end = re.search(r"^\S", text[after:], re.M)
    stop = after + (end.start() if end else len(text[after:]))
    body = text[m.start():stop]
    last = [k.start() for k in re.finditer(r"^    \S", body, re.M)][-1]
    at = m.start() + last
    return text[:at] + lines.rstrip("\n") + "\n" + text[at:]
