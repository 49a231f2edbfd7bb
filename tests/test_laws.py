"""The contact laws as modules (granular_cli/physics/laws/): what each declares, its plain
per-contact kernels against the formulas written out by hand (docs/MODEL.md §1, §3, §7), and
the chain's hash (physics/chain.py), which is the beads' whatever the law."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import small_spec
from granular_cli import spec_from_dict
from granular_cli.physics import laws
from granular_cli.physics.laws import fput3, fput4, harmonic, hertz

ROOT = Path(__file__).resolve().parent.parent


def test_the_laws_are_the_spec_models_with_distinct_codes():
    from granular_cli.names import MODEL_NAMES

    assert tuple(laws.LAWS) == MODEL_NAMES == ("hertz", "harmonic", "fput3", "fput4")
    codes = {hertz.CODE: (laws.LAWS["hertz"], True), hertz.CODE_SONIC: (laws.LAWS["hertz"], False),
             harmonic.CODE: (laws.LAWS["harmonic"], True), fput3.CODE: (laws.LAWS["fput3"], True),
             fput4.CODE: (laws.LAWS["fput4"], True)}
    assert sorted(codes) == [0, 1, 2, 3, 4]
    for code, want in codes.items():
        assert laws.form_of(code) == want


def test_what_each_law_declares():
    """Precompression, spectrum, linearity, conservation, runaway (docs/STABILITY.md: fput4
    from u = 1.2, fput3 from 1.7, Hertz and the harmonic chain none)."""
    L = laws.LAWS
    assert [n for n, x in L.items() if x.needs_precompression] == ["harmonic", "fput3", "fput4"]
    assert [n for n, x in L.items() if x.linear] == ["harmonic"]
    assert all(x.conservative for x in L.values())
    assert {n: x.runaway for n, x in L.items()} == {"hertz": None, "harmonic": None,
                                                     "fput3": 1.7, "fput4": 1.2}
    assert laws.with_runaway() == ("fput3", "fput4")
    assert L["hertz"].has_linear_spectrum(True) and not L["hertz"].has_linear_spectrum(False)
    assert not laws.linear_spectrum(hertz.CODE_SONIC) and laws.linear_spectrum(hertz.CODE)
    for name in ("harmonic", "fput3", "fput4"):
        with pytest.raises(ValueError, match=f"model: '{name}' needs chain.precompression"):
            L[name].form_for(False)
    assert L["hertz"].sonic.overlap is False and L["hertz"].form.overlap is True


def test_the_law_kernels_against_the_formulas():
    """At x = 0.3 and -0.2 with delta' = 2, A' = 1/6 delta'^(-3/2) (the static force 1/6), K' = 0.7:
    Hertz (1/6)((1 + x/delta')^(3/2) - 1), stiffness (1/4) sqrt(1 + x/delta') / delta', V the
    integral of the force from 0; F = 0: A' x^(3/2); the harmonic chain K' x; the FPUT laws
    K2 x + K3 x^2 (+ K4 x^3) and their stiffness and potential."""
    d, K, K3, K4 = 2.0, 0.7, 0.05, -0.01
    A = 1.0 / 6.0 * d ** -1.5
    for x in (0.3, -0.2):
        y = x / d
        c, k = hertz.force_stiffness(x, A, 1 / d, K, K3, K4)
        assert hertz.force(x, A, 1 / d, K, K3, K4) == pytest.approx(((1 + y) ** 1.5 - 1) / 6, rel=1e-14)
        assert c == pytest.approx(((1 + y) ** 1.5 - 1) / 6, rel=1e-14)
        assert k == pytest.approx(0.25 * math.sqrt(1 + y) / d, rel=1e-14)
        # V = int_0^x c = (1/6)[(2/5) d ((1+y)^(5/2) - 1) - x]
        assert hertz.energy(x, A, d, 1 / d, K, K3, K4) == pytest.approx(
            (0.4 * d * ((1 + y) ** 2.5 - 1) - x) / 6, rel=1e-12)
        assert harmonic.force_stiffness(x, A, 1 / d, K, K3, K4) == (K * x, K)
        assert harmonic.energy(x, A, d, 1 / d, K, K3, K4) == pytest.approx(0.35 * x * x)
        assert fput3.force(x, A, 1 / d, K, K3, K4) == pytest.approx(K * x + K3 * x * x)
        assert fput3.force_stiffness(x, A, 1 / d, K, K3, K4)[1] == pytest.approx(K + 2 * K3 * x)
        assert fput3.energy(x, A, d, 1 / d, K, K3, K4) == pytest.approx(K * x * x / 2 + K3 * x ** 3 / 3)
        assert fput4.force(x, A, 1 / d, K, K3, K4) == pytest.approx(K * x + K3 * x * x + K4 * x ** 3)
        assert fput4.force_stiffness(x, A, 1 / d, K, K3, K4)[1] == pytest.approx(
            K + 2 * K3 * x + 3 * K4 * x * x)
        assert fput4.energy(x, A, d, 1 / d, K, K3, K4) == pytest.approx(
            K * x * x / 2 + K3 * x ** 3 / 3 + K4 * x ** 4 / 4)
    assert hertz.sonic_force_stiffness(0.3, A, 0, K, K3, K4) == pytest.approx(
        (A * 0.3 ** 1.5, 1.5 * A * 0.3 ** 0.5))
    assert hertz.sonic_force(-0.3, A, 0, K, K3, K4) == 0.0  # F = 0: no tension, no touch
    assert hertz.sonic_force_stiffness(-0.3, A, 0, K, K3, K4) == (0.0, 0.0)
    assert hertz.sonic_energy(-0.3, A, 0, 0, K, K3, K4) == 0.0
    assert hertz.sonic_energy(0.3, A, 0, 0, K, K3, K4) == pytest.approx(0.4 * A * 0.3 ** 2.5)
    assert hertz.force(-5.0, A, 1 / d, K, K3, K4) == -1.0 / 6.0  # a gap: the static force gone


def test_the_chain_hash_is_the_beads_whatever_the_law():
    """The hash is the sha256 of radii, 1/m' and A' (float64, little-endian), its first 8
    bytes as a signed integer, written out here; equal for the four laws and F = 0 on the same
    draw; another seed or the overlap's turn of the beads changes it."""
    from granular_cli.initial import make_chain

    base = small_spec(**{"chain.N": 120})
    chains = [make_chain(spec_from_dict({**base, "model": m}), 2) for m in laws.LAWS]
    chains.append(make_chain(spec_from_dict({**base, "chain": {**base["chain"],
                                                                "precompression": False}}), 2))
    c = chains[0]
    h = hashlib.sha256(c.radii.astype("<f8").tobytes() + c.invm.astype("<f8").tobytes()
                       + c.A.astype("<f8").tobytes()).digest()
    assert c.hash == int.from_bytes(h[:8], "little", signed=True)
    assert {x.hash for x in chains} == {c.hash}
    assert make_chain(spec_from_dict(base), 3).hash != c.hash
    assert make_chain(spec_from_dict({**base, "ensemble": {"seed": 8}}), 2).hash != c.hash
    turned = spec_from_dict(small_spec(**{"chain.N": 120, "excitation.overlap": {"within": 20}}))
    assert make_chain(turned, 2).turned[0] != 60  # the drawn chain is turned: other beads order
    assert make_chain(turned, 2).hash != c.hash


def test_the_kernel_cache_follows_every_law_module():
    """numba's cache folder is named by a hash of the sources the kernels compile in: every
    module of physics/laws/ is one (an edited law compiles afresh)."""
    from granular_cli._numba_cache import kernel_sources

    sources = {p.resolve() for p in kernel_sources()}
    for p in (ROOT / "granular_cli" / "physics" / "laws").glob("*.py"):
        assert p.resolve() in sources, p.name
    assert (ROOT / "granular_cli" / "physics" / "chain.py").resolve() in sources


def test_a_law_without_an_advice_row_gets_no_advice_not_a_crash():
    """advice.py reads the laws' rows; a spec whose model the table does not measure gets the
    one "no measured advice" line."""
    from granular_cli import advice

    assert advice.CHEAPEST_FIRST == ("harmonic", "fput3", "fput4", "hertz")
    assert advice.SPEEDUP == {"hertz": 1.0, "fput4": 1.92, "fput3": 2.07, "harmonic": 3.53}
    s = spec_from_dict(small_spec(**{"excitation.amplitude": 0.1}))
    other = SimpleNamespace(model="fput5", chain=s.chain, excitation=s.excitation,
                            linear_spectrum=True)
    assert advice.no_advice_reason(other).startswith("model fput5")
    lines, warnings = advice.advice_lines(other)
    assert lines[0].startswith("model: no measured advice for model fput5") and not warnings


def test_no_module_but_the_laws_tests_a_model_name():
    """Spec checks, advice, modes, forecast, stability, status and pairing ask the law: no
    other module compares ``model`` with a law's name, nor asks "precompression is false"."""
    pkg = ROOT / "granular_cli"
    names = [f'"{n}"' for n in laws.LAWS]
    for path in pkg.rglob("*.py"):
        rel = path.relative_to(pkg).as_posix()
        if rel.startswith("physics/laws/"):
            continue
        text = path.read_text()
        for line in text.splitlines():
            code = line.split("#", 1)[0]
            if "model" in code and any(op in code for op in ("==", "!=", " in ")):
                assert not any(n in code for n in names), f"{rel}: {line.strip()}"
            assert "not spec.chain.precompression" not in code, f"{rel}: {line.strip()}"
            assert "not c.precompression" not in code, f"{rel}: {line.strip()}"


def test_a_law_that_is_not_conservative_is_refused_in_one_line(monkeypatch):
    """The blow-up check, energy_tolerance and dt: auto compare H with H(0): a law that does not
    conserve H (Law.conservative False) is refused by the spec, naming the laws allowed."""
    import dataclasses

    from granular_cli import SpecError

    monkeypatch.setitem(laws.LAWS, "fput3", dataclasses.replace(laws.LAWS["fput3"],
                                                                conservative=False))
    with pytest.raises(SpecError, match=r"model: 'fput3' does not conserve the energy.*"
                                        r"allowed: a conservative law \(hertz, harmonic, fput4\)"):
        spec_from_dict(small_spec(model="fput3"))
    assert spec_from_dict(small_spec(model="fput4")).law.conservative


def test_the_sonic_vacuum_at_rest_has_no_dt_limit_but_a_compressed_one_has():
    """stability.dt_limit asks the law whether the chain at rest has linear waves: F = 0 at
    rest has none (None), F = 0 compressed and F > 0 at rest have a limit."""
    from granular_cli.numerics.stability import dt_limit
    from granular_cli.physics.initial import make_chain

    sonic = make_chain(spec_from_dict(small_spec(**{"chain.precompression": False})), 0)
    u = np.zeros(sonic.N + 2)
    assert dt_limit(sonic, u, "ABA864") is None
    u[1:-1] = -1e-3 * np.arange(1, sonic.N + 1)  # every contact compressed
    assert dt_limit(sonic, u, "ABA864").dt_safe > 0
    pre = make_chain(spec_from_dict(small_spec()), 0)
    assert dt_limit(pre, np.zeros(pre.N + 2), "ABA864").dt_safe > 0


def test_the_kernel_cache_follows_every_module_the_kernels_import():
    """numba freezes what a kernel reads of another module (its functions, its constants) into
    the compiled code: every granular_cli module a kernel module imports from must be among
    the hashed sources, so that an edit of it (a boundary's motion, a method's stage codes)
    compiles afresh rather than loading a stale kernel."""
    import ast

    from granular_cli._numba_cache import KERNEL_MODULES, kernel_sources

    pkg = ROOT / "granular_cli"
    sources = {p.resolve() for p in kernel_sources()}
    for name in KERNEL_MODULES:
        path = pkg.joinpath(*name.split(".")).with_suffix(".py")
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom) or node.level == 0:
                continue
            base = path.parent
            for _ in range(node.level - 1):
                base = base.parent
            target = base.joinpath(*(node.module or "").split("."))
            files = [target.with_suffix(".py")] if target.with_suffix(".py").exists() else [
                target.joinpath(f"{a.name}.py") for a in node.names]  # from ..physics.laws import x
            for f in files:
                assert f.resolve() in sources, f"{name} imports {f.relative_to(pkg)}"
