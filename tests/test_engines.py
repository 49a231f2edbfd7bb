"""The engine seam under the stepper (granular_cli/engines/) and the identity rules that decide
which engines' realizations may be mixed (granular_cli/identity.py)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from conftest import StopAt, small_spec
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


class _Batching(Engine):
    """A batch engine for the driver's tests: it records the realizations of each advance (the
    chain tuple's identity tells them apart) and runs them through the CPU engine."""

    name = "batching"
    bit_identical = True
    batch = 3

    def __init__(self):
        self.batches = []

    def advance(self, jobs):
        self.batches.append(len(jobs))
        DEFAULT.advance(jobs)


def _same(a: dict, b: dict):
    assert set(a) == set(b)
    for k in a:
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=True), k


@pytest.mark.parametrize("over", [
    {},  # SABA2C, the window, a blow-up check between samples
    {"integration.energy_tolerance": 1e-12, "integration.retries": 2, "integration.dt": 0.4,
     "model": "fput4"},  # attempts abandoned at different steps: the side-by-side breaks up
    {"integration.method": "ABA2", "observe": {"gali": {"orders": [2, 3]}, "lyapunov": {}}},
])
def test_an_engine_of_batch_3_advances_the_realizations_side_by_side_bit_for_bit(monkeypatch,
                                                                                over):
    """integration.engine names an engine of batch 3: the driver groups the run's 5
    realizations by 3 and 2 and hands each advance of every realization still going to one
    engine call; every realization's numbers are run_realization's with the default engine."""
    from granular_cli.ensemble.backends import run_realizations
    from granular_cli.realization import run_realization

    eng = _Batching()
    monkeypatch.setitem(ENGINES, "batching", eng)
    d = small_spec(**{"ensemble.realizations": 5, **over})
    plain = spec_from_dict(d)
    batched = spec_from_dict({**d, "integration": {**d["integration"], "engine": "batching"}})
    assert batched.physics_hash() == plain.physics_hash()  # bit-identical: nothing added
    got = run_realizations(batched, n_jobs=1, progress=False)
    assert sorted(got) == [0, 1, 2, 3, 4]
    for i in range(5):
        _same(got[i], run_realization(plain, i))
    assert max(eng.batches) == 3 and 2 in eng.batches
    if "integration.retries" in over:  # each realization was computed again at dt / 2
        assert all(float(got[i]["dt_used"]) < 0.4 for i in range(5))
    assert all(1 <= b <= 3 for b in eng.batches)


def test_realizations_side_by_side_stop_and_resume_bit_for_bit(monkeypatch):
    """A stop request inside a group: each realization saves its own state and stops (None);
    resumed side by side, each ends bit-identical to a run that went through."""
    from granular_cli.realization import run_realization, run_together

    monkeypatch.setitem(ENGINES, "batching", _Batching())
    spec = spec_from_dict(small_spec(**{"integration.engine": "batching"}))
    stops = {0: StopAt(5), 1: StopAt(9), 2: StopAt()}
    first = dict(run_together(spec, stops))
    assert first[0] is None and first[1] is None and first[2] is not None
    again = dict(run_together(spec, {i: StopAt(state=stops[i].state) for i in (0, 1)}))
    for i in (0, 1):
        _same(again[i], run_realization(spec, i))
    _same(first[2], run_realization(spec, 2))


def test_an_engine_that_is_not_bit_identical_named_by_the_spec_gets_hashes_of_its_own(
        monkeypatch):
    class Loose(Engine):
        name = "loose"
        bit_identical = False

    monkeypatch.setitem(ENGINES, "loose", Loose())
    d = small_spec()
    loose = spec_from_dict({**d, "integration": {**d["integration"], "engine": "loose"}})
    same = spec_from_dict({**d, "integration": {**d["integration"], "engine": "numba-cpu"}})
    assert loose.physics_hash() == identity.physics_hash(spec_from_dict(d), Loose())
    assert loose.physics_hash() != spec_from_dict(d).physics_hash() == same.physics_hash()
    assert "engine" not in spec_from_dict(d).to_yaml()  # absent: the text of earlier specs


def test_an_unknown_engine_in_the_spec_is_one_line_naming_those_allowed():
    from granular_cli.spec import SpecError

    d = small_spec(**{"integration.engine": "gpu"})
    with pytest.raises(SpecError, match=r"integration.engine.*engine 'gpu' is unknown; "
                                        r"allowed: numba-cpu"):
        spec_from_dict(d)


def test_the_designed_engine_named_by_a_spec_writes_the_default_engines_run_file(
        monkeypatch, tmp_path):
    """DESIGN.md's Collecting engine in ENGINES and named by integration.engine: the run file
    (every variable) is the default engine's, and its advances came in batches (a batch of 64
    takes all 4 realizations of the one worker: every call but the last few holds 4)."""
    import xarray as xr

    from granular_cli import run

    Collecting = _design_engine()
    eng = Collecting()
    monkeypatch.setitem(ENGINES, eng.name, eng)
    d = small_spec(**{"ensemble.realizations": 4, "observe": {"lyapunov": {}},
                      "integration.method": "ABA864"})
    run(spec_from_dict(d), tmp_path / "default.nc", n_jobs=1, progress=False)
    d["integration"]["engine"] = "collecting"
    run(spec_from_dict(d), tmp_path / "collecting.nc", n_jobs=1, progress=False)
    a, b = xr.open_dataset(tmp_path / "default.nc"), xr.open_dataset(tmp_path / "collecting.nc")
    assert set(a.data_vars) == set(b.data_vars)
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["spec_hash"] == b.attrs["spec_hash"]
    assert max(eng.batches) == 4 and len(eng.batches) > 10


def _files_equal(a_path, b_path):
    import xarray as xr

    a, b = xr.open_dataset(a_path), xr.open_dataset(b_path)
    assert set(a.data_vars) == set(b.data_vars)
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["spec_hash"] == b.attrs["spec_hash"]


def test_a_grouped_run_stopped_by_sigterm_saves_each_state_and_resumes_bit_for_bit(
        monkeypatch, tmp_path):
    """Through the pipeline (the checkpoint's states, the stop file): a SIGTERM while a group
    of 3 runs side by side; every realization of the group saves its own state, the run stops
    (Interrupted), and the rerun resumes each from its state to the default engine's file."""
    import os
    import signal

    from granular_cli import run
    from granular_cli.ensemble.outcome import Interrupted
    from granular_cli.ensemble.states import RealizationState

    eng = _Batching()
    monkeypatch.setitem(ENGINES, "batching", eng)
    d = small_spec(**{"chain.N": 300, "integration.t_max": 1500.0})
    run(spec_from_dict(d), tmp_path / "default.nc", n_jobs=1, progress=False)
    d["integration"]["engine"] = "batching"
    monkeypatch.setattr(RealizationState, "CHECK_STOP_EVERY", 0.0)  # every look sees the file
    look = RealizationState.stop_requested
    count = {"looks": 0}

    def signalled_at_the_40th_look(self):
        count["looks"] += 1
        if count["looks"] == 40:
            os.kill(os.getpid(), signal.SIGTERM)
        return look(self)

    monkeypatch.setattr(RealizationState, "stop_requested", signalled_at_the_40th_look)
    out = tmp_path / "batched.nc"
    with pytest.raises(Interrupted):
        run(spec_from_dict(d), out, n_jobs=1, progress=False)
    states = sorted(p.name for p in (tmp_path / ".batched.nc.parts").glob("s*.npz"))
    assert states == ["s000000.npz", "s000001.npz", "s000002.npz"] and not out.exists()
    monkeypatch.setattr(RealizationState, "stop_requested", look)
    restore, restored = RealizationState.restore, []

    def counted(self):
        state = restore(self)
        restored.append(state is not None and int(state["_step"]) > 0)
        return state

    monkeypatch.setattr(RealizationState, "restore", counted)
    run(spec_from_dict(d), out, n_jobs=1, progress=False)
    assert restored == [True, True, True]  # each went on from where it stopped
    _files_equal(tmp_path / "default.nc", out)


def test_a_failing_realization_of_a_group_is_raised_after_the_others_are_saved(monkeypatch,
                                                                             tmp_path):
    """--strict with energy_tolerance 5e-7: of realizations 0, 1, 2 (one group of 3) the third
    passes it (its largest error is ~1e-6; 0 and 1 stay near 2e-7): the run fails in one line
    (RunFailure, no run file), as with the default engine, and the two that finished are
    saved as checkpoint parts, as the default engine saves them."""
    from granular_cli import run
    from granular_cli.ensemble.outcome import RunFailure

    monkeypatch.setitem(ENGINES, "batching", _Batching())
    d = small_spec(**{"integration.energy_tolerance": 5e-7})
    parts = {}
    for engine in (None, "batching"):
        if engine:
            d["integration"]["engine"] = engine
        out = tmp_path / f"{engine}.nc"
        with pytest.raises(RunFailure, match="realization 2: energy error"):
            run(spec_from_dict(d), out, n_jobs=1, progress=False, strict=True)
        assert not out.exists()
        parts[engine] = sorted(p.name for p in (tmp_path / f".{engine}.nc.parts").glob("r*.npz"))
    assert parts[None] == parts["batching"] == ["r000000.npz", "r000001.npz"]


def test_a_spread_engines_groups_keep_every_worker_busy():
    """An engine of batch 64 over 16 realizations and 4 workers: 4 groups of 4, not one of 16;
    with one worker one group; the CPU engine: one realization a group."""
    from granular_cli.ensemble.backends import _groups

    class Wide(Engine):
        name, batch = "wide", 64

    spec = spec_from_dict(small_spec())
    assert _groups(spec, list(range(5)), 2) == [[0], [1], [2], [3], [4]]
    ENGINES["wide"] = Wide()
    try:
        d = small_spec()
        wide = spec_from_dict({**d, "integration": {**d["integration"], "engine": "wide"}})
        assert _groups(wide, list(range(16)), 4) == [list(range(k, k + 4)) for k in (0, 4, 8, 12)]
        assert _groups(wide, list(range(16)), 1) == [list(range(16))]
        assert _groups(wide, list(range(16))) == [list(range(16))]  # Dask: the batch
        assert _groups(wide, list(range(10)), 4) == [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9]]
    finally:
        del ENGINES["wide"]


def test_jobs_advance_the_state_and_the_set_as_advance_does():
    """Stepper.jobs, each job advanced by the engine, against Stepper.advance: the same orbit
    and the same tangent set (its orthonormalizations at every check_time), bit for bit, over
    calls that cross several check times."""
    from granular_cli.initial import initial_state, make_chain
    from granular_cli.observe.gali import initial_vectors
    from granular_cli.stepper import Stepper

    spec = spec_from_dict(small_spec(**{"chain.N": 80, "excitation.amplitude": 5.0,
                                        "integration.method": "ABA2",
                                        "observe": {"gali": {"orders": [2, 3]}}}))
    chain = make_chain(spec, 0)
    ends = []
    for how in ("advance", "jobs"):
        u, p = initial_state(spec, chain)
        w = initial_vectors(spec, chain, 0)
        st = Stepper(chain, "ABA2", 0.05, window=True, start=spec.site)
        st.follow(w)
        step = 0
        for n in (150, 330, 410, 700):  # check_time 10 = 200 steps: every call crosses one
            if how == "advance":
                st.advance(u, p, n, step)
            else:
                for job in st.jobs(u, p, n, step):
                    DEFAULT.advance([job])
            step += n
        ends.append((u.copy(), p.copy(), w.du.copy(), w.dp.copy(), w.log_r.copy()))
    for a, b in zip(*ends):
        assert np.array_equal(a, b)
    assert np.all(ends[0][4] != 0)  # the set was orthonormalized (its ln R_ii accumulated)


def test_the_resource_estimate_counts_a_workers_whole_group(monkeypatch):
    """A worker of an engine of batch 4 holds 4 realizations at once: 4 times the default
    worker's memory above the process itself, and no more workers than groups (8
    realizations, -j 4: 2); the CPU engine's estimate is unchanged."""
    from granular_cli.estimates.resources import BASE_PROCESS, estimate

    class Four(Engine):
        name, batch = "four", 4

    monkeypatch.setitem(ENGINES, "four", Four())
    d = small_spec(**{"ensemble.realizations": 8})
    one = estimate(spec_from_dict(d), 4)
    d["integration"]["engine"] = "four"
    four = estimate(spec_from_dict(d), 4)
    assert (one.n_jobs, one.batch, four.n_jobs, four.batch) == (4, 1, 2, 4)
    assert four.worker_bytes - BASE_PROCESS == 4 * (one.worker_bytes - BASE_PROCESS)
    assert four.state_bytes == one.state_bytes and four.main_bytes == one.main_bytes
