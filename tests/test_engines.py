"""The engine seam under the stepper (granular_cli/engines/) and the identity rules that decide
which engines' realizations may be mixed (granular_cli/identity.py)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from conftest import small_spec
from granular_cli import identity, spec_from_dict
from granular_cli.engines import DEFAULT, ENGINES, Engine, get_engine

DESIGN = Path(__file__).resolve().parent.parent / "docs" / "DESIGN.md"


def _design_engine():
    """The engine of DESIGN.md's "Add an engine", as written there."""
    text = DESIGN.read_text()
    section = text[text.index("## Add an engine"):text.index("## Identity")]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope = {}
    exec(compile(code, str(DESIGN), "exec"), scope)
    return scope["Collecting"]


def _advance(engine, steps=400):
    from granular_cli.initial import initial_state, make_chain
    from granular_cli.stepper import Stepper

    spec = spec_from_dict(small_spec(**{"chain.N": 120}))
    chain = make_chain(spec, 0)
    u, p = initial_state(spec, chain)
    st = Stepper(chain, "ABA864", 0.1, window=True, start=spec.site, engine=engine)
    for _ in range(4):
        st.advance(u, p, steps // 4)
    return u, p


def test_the_default_engine_is_the_bit_identical_numba_cpu_engine():
    assert DEFAULT is ENGINES["numba-cpu"] and DEFAULT.bit_identical and DEFAULT.batch == 1
    with pytest.raises(ValueError, match="engine 'gpu' is unknown; allowed: numba-cpu"):
        get_engine("gpu")


def test_a_new_engine_as_designed_advances_bit_for_bit_as_the_default():
    """DESIGN.md's collecting engine: the stepper hands it every advance (one job each), and
    its numbers are the default engine's, bit for bit."""
    Collecting = _design_engine()
    eng = Collecting()
    u, p = _advance(eng)
    u0, p0 = _advance(None)
    assert eng.batches == [1, 1, 1, 1]
    assert np.array_equal(u, u0) and np.array_equal(p, p0) and np.any(p != 0)


def test_an_engine_that_is_not_bit_identical_gets_hashes_of_its_own():
    """A bit-identical engine leaves every hash as files made before engines had names carry
    it; one that is not is hashed by its name (never mixed with another's realizations)."""
    spec = spec_from_dict(small_spec())

    class Loose(Engine):
        name = "loose"
        bit_identical = False

    assert identity.physics_hash(spec, DEFAULT) == identity.physics_hash(spec) == spec.physics_hash()
    assert identity.realization_hash(spec, DEFAULT) == spec.realization_hash()
    assert identity.physics_hash(spec, Loose()) != spec.physics_hash()
    assert identity.realization_hash(spec, Loose()) != spec.realization_hash()
    assert identity.count_hashes(spec, [3], Loose()) != spec.count_hashes([3])
    assert spec.count_hashes([3]) == {spec.physics_hash()}  # small_spec has 3 realizations
    assert identity.spec_identity(spec, Loose())["engine"] == "loose"
    assert "engine" not in identity.spec_identity(spec, DEFAULT)


def test_what_does_not_change_a_number_is_not_in_the_identity():
    """The output path, the walls warning, the window, the backend and the checkpoint interval
    leave the hash; the seed, the law and dt do not."""
    spec = small_spec()
    h = spec_from_dict(spec).physics_hash()
    for key, value in (("output.path", "other.nc"), ("output.walls", "expected"),
                       ("integration.window", False), ("checkpoint.interval", 5.0)):
        assert spec_from_dict(small_spec(**{key: value})).physics_hash() == h, key
    for key, value in (("ensemble.seed", 8), ("model", "harmonic"), ("integration.dt", 0.05)):
        assert spec_from_dict(small_spec(**{key: value})).physics_hash() != h, key
