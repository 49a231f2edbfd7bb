"""The gap, front and eta definitions, pinned by hand-computed cases (docs/ANALYSIS.md):
gaps from t = 0 and "ever open" (checked before every kick), the front as the leading edge with
gamma only for pulse fronts, eta fitted beyond the core with the inner fit kept.

Expectations are written out here (or computed by a plain Python loop written here), never
produced by the code under test.
"""

import numpy as np
import pytest
import xarray as xr

from granular_cli import spec_from_dict
from granular_cli.analysis import (AnalysisParams, GAP_NEAR, Reduction, fronts, is_pulse_front,
                                   leading_pulse, profile_fits, reduce_gaps)
from granular_cli.initial import initial_state, make_chain
from granular_cli.realization import run_realization
from granular_cli.stepper import Stepper
from granular_cli.integrators import watch_gaps
from granular_cli.observe import make_schedule
from granular_cli.observe.gaps import gap_contacts


# -- the gap watch ------------------------------------------------------------------------------

def test_watch_gaps_by_hand():
    """delta_n + u_{n-1} - u_n for contacts 1..4 of u = (0, .3, 1.2, 1.0, 0):
    1 + 0 - .3 = .7; .5 + .3 - 1.2 = -.4 (open); .1 + 1.2 - 1 = .3; .2 + 1 - 0 = 1.2."""
    u = np.array([0.0, 0.3, 1.2, 1.0, 0.0])
    delta = np.array([0.0, 1.0, 0.5, 0.1, 0.2])
    first = np.full(4, -1, np.int64)
    watch_gaps(u, delta, 1, first, 7, 1, 4)
    assert first.tolist() == [-1, 7, -1, -1]
    u[3] = 1.4  # contact 3: .1 + 1.2 - 1.4 = -.1 opens; contact 2 (.5 + .3 - 1.2) stays first at 7
    watch_gaps(u, delta, 1, first, 9, 1, 4)
    assert first.tolist() == [-1, 7, 9, -1]
    first = np.full(2, -1, np.int64)  # contacts 3, 4 only (watch_lo = 3)
    watch_gaps(u, delta, 3, first, 2, 1, 4)
    assert first.tolist() == [2, -1]
    delta[2] = 0.95  # with the static overlap contact 2 is closed: .95 + .3 - 1.2 = .05
    first = np.full(4, -1, np.int64)
    watch_gaps(u, delta, 1, first, 0, 1, 4)
    assert first.tolist() == [-1, -1, 0, -1]
    first = np.full(4, -1, np.int64)  # only contacts 1, 2 looked at (the window's)
    watch_gaps(u, delta, 1, first, 0, 1, 2)
    assert first.tolist() == [-1, -1, -1, -1]
    watch_gaps(u, delta, 1, first, 5, 3, 9)
    assert first.tolist() == [-1, -1, 5, -1]


def _gappy_spec(**over):
    d = {"chain": {"N": 120, "alpha": 2.0},
         "excitation": {"kind": "momentum", "amplitude": 3.0},
         "ensemble": {"realizations": 1, "seed": 2},
         "integration": {"method": "ABA2", "dt": 0.05, "t_max": 40.0},
         "observe": {"gaps": {"half_width": 15, "interval": 4.0}}}
    for k, v in over.items():
        d[k].update(v)
    return spec_from_dict(d)


def test_watch_in_one_call_matches_a_step_by_step_loop():
    """ABA2 (drift tau/2, kick, drift tau/2): the kick of step k uses u_k + tau/2 p_k / m.  A loop
    written here steps one step per call and checks every contact at that u; the watch of one
    call over all steps must give the same first-opening step of every contact."""
    spec = _gappy_spec()
    chain = make_chain(spec, 0)
    contacts = gap_contacts(spec)
    n = 800
    u, p = initial_state(spec, chain)
    st = Stepper(chain, "ABA2", 0.05)
    st.watch(contacts)
    st.advance(u, p, n, 0)
    got = st.first_open.copy()

    u, p = initial_state(spec, chain)
    one = Stepper(chain, "ABA2", 0.05)
    expect = np.full(contacts.size, -1)
    for k in range(n):
        uk = u + 0.5 * 0.05 * p * chain.invm  # the u of step k's kick
        for j, c in enumerate(contacts):
            if expect[j] < 0 and chain.delta[c] + uk[c - 1] - uk[c] < 0:
                expect[j] = k
        one.advance(u, p, 1)
    assert (expect >= 0).sum() >= 3  # gaps do open, at different steps
    assert len(set(expect[expect >= 0])) >= 2
    np.testing.assert_array_equal(got, expect)


def test_watch_numbers_steps_from_step0():
    spec = _gappy_spec()
    chain = make_chain(spec, 0)
    contacts = gap_contacts(spec)
    u, p = initial_state(spec, chain)
    st = Stepper(chain, "ABA2", 0.05)
    st.watch(contacts)
    st.advance(u, p, 300, 0)
    whole = st.first_open.copy()
    u, p = initial_state(spec, chain)
    st = Stepper(chain, "ABA2", 0.05)
    st.watch(contacts)
    st.advance(u, p, 100, 0)
    st.advance(u, p, 200, 100)  # a second call: its steps are numbered 100 ...
    seen = whole >= 0
    assert seen.sum() >= 3
    # the split call changes only the rounding of the merged drift; no opening is that close
    np.testing.assert_array_equal(st.first_open, whole)


def test_realization_records_t0_and_ever_open_displacement():
    """Displacement u = 1.5 of bead n0: at t = 0 contact n0 (between n0 - 1 and n0) has
    overlap delta_n0 + 0 - 1.5, open iff delta_n0 < 1.5; contact n0 + 1 is compressed."""
    spec = _gappy_spec(excitation={"kind": "displacement", "amplitude": 1.5})
    chain = make_chain(spec, 0)
    n0 = spec.site
    contacts = gap_contacts(spec)
    res = run_realization(spec, 0)
    sched = make_schedule(spec)
    assert sched.gaps[0] == 0 and res["gap_open"].shape[0] == sched.gaps.size
    at0 = res["gap_open"][0]
    expect0 = np.array([1 if (c == n0 and chain.delta[n0] < 1.5) else 0 for c in contacts])
    assert chain.delta[n0] < 1.5  # this seed and radius: the excited contact starts open
    np.testing.assert_array_equal(at0, expect0)
    j0 = int(np.flatnonzero(contacts == n0)[0])
    assert res["gap_ever_open"][j0] == 1 and res["gap_first_open_time"][j0] == 0.0
    # ever open covers every snapshot, and the first time is no later than the first snapshot
    snap = res["gap_open"].max(axis=0)
    assert np.all(res["gap_ever_open"] >= snap)
    t_grid = sched.gaps * sched.dt
    for j in np.flatnonzero(snap):
        first_snap = t_grid[np.flatnonzero(res["gap_open"][:, j])[0]]
        assert res["gap_first_open_time"][j] <= first_snap
    never = res["gap_ever_open"] == 0
    assert np.isnan(res["gap_first_open_time"][never]).all()
    assert np.isfinite(res["gap_first_open_time"][~never]).all()


def test_watch_survives_a_stop_and_resume(tmp_path):
    """A state saved mid-run carries the first-opening times; the resumed run ends equal."""
    from granular_cli.realization import StopRequested

    spec = _gappy_spec()
    full = run_realization(spec, 0)

    class Stopper:
        def __init__(self):
            self.saved, self.calls = None, 0

        def stop_requested(self):
            self.calls += 1
            return self.calls == 40

        def save_due(self):
            return False

        def save(self, state):
            self.saved = {k: np.array(v, copy=True) for k, v in state.items()}

        def restore(self):
            return None

    s = Stopper()
    with pytest.raises(StopRequested):
        run_realization(spec, 0, None, False, s)
    assert s.saved is not None and int(s.saved["_step"]) > 0

    class Resume(Stopper):
        def stop_requested(self):
            return False

        def restore(self):
            return self.saved

    r = Resume()
    r.saved = s.saved
    again = run_realization(spec, 0, None, False, r)
    for k in ("gap_ever_open", "gap_first_open_time", "gap_open"):
        np.testing.assert_array_equal(again[k], full[k])
    assert full["gap_ever_open"].sum() >= 3


# -- the gap analysis -----------------------------------------------------------------------------

def test_gap_reduction_by_hand():
    """4 realizations, contacts n0-5 .. n0+5, grid t = 0, 10, ..., 60:
    r0 opens contact n0 at t = 0 (open on the t = 0 snapshot); r1 only contact n0+5 at 30 (not
    near); r2 contact n0-4 at 50 (near: |n - n0| = 4); r3 never."""
    n0 = 50
    contacts = np.arange(n0 - 5, n0 + 6)
    tg = np.arange(0.0, 61.0, 10.0)
    first = np.full((4, contacts.size), np.nan)
    first[0, 5] = 0.0
    first[1, 10] = 30.0
    first[2, 1] = 50.0
    snap = np.zeros((4, tg.size, contacts.size), np.uint8)
    snap[0, 0, 5] = 1
    ds = xr.Dataset({"gap_open": (("realization", "gap_time", "contact"), snap),
                     "gap_ever_open": (("realization", "contact"),
                                       np.isfinite(first).astype(np.uint8)),
                     "gap_first_open_time": (("realization", "contact"), first)},
                    coords={"gap_time": tg, "contact": contacts})
    ctx = Reduction(ds, AnalysisParams(), "x", 50, n0, np.zeros(3), 4)
    out, coords, attrs = reduce_gaps(ctx)
    assert GAP_NEAR == 4
    assert attrs["gap_open_t0_n0"] == 0.25
    assert attrs["gap_ever_near"] == 0.5  # r0 and r2
    assert attrs["gap_ever_any"] == 0.75  # and r1
    np.testing.assert_array_equal(out["gap_opened_fraction"][1],
                                  [0.25, 0.25, 0.25, 0.25, 0.25, 0.5, 0.5])
    ever = out["gap_ever_probability"][1]
    assert ever[5] == 0.25 and ever[10] == 0.25 and ever[1] == 0.25 and ever.sum() == 0.75
    np.testing.assert_array_equal(out["gap_probability"][1][0], [0] * 5 + [0.25] + [0] * 5)


# -- the front ------------------------------------------------------------------------------------

def _snapshot(N, n0, core=1.0, pulse_at=None, pulse=0.0, tail=1e-7):
    """|v| = core on n0-2..n0+2, a 6-bead pulse of height ``pulse`` ending at n0+pulse_at,
    and one bead of ``tail`` (below 1e-6 of the max) just beyond it."""
    v = np.zeros(N)
    v[n0 - 2:n0 + 3] = core
    if pulse_at is not None:
        v[n0 + pulse_at - 5:n0 + pulse_at + 1] = pulse
        v[n0 + pulse_at + 1] = tail
    return v


def test_front_is_the_leading_edge_not_the_core():
    """A core of |v| = 1 and a precursor of 1e-3 ending 300 sites out: the edge is at 300 (the
    0.05 threshold of version 0.2 gave 2, the core's edge); not a pulse front (1e-3 < 0.05)."""
    v = _snapshot(1000, 400, pulse_at=300, pulse=1e-3)
    nf, k = leading_pulse(v, 400)
    assert nf == 300 and 295 <= k - 400 <= 300
    assert not is_pulse_front(v, 400)
    v2 = _snapshot(1000, 400, pulse_at=300, pulse=0.5)
    assert leading_pulse(v2, 400)[0] == 300 and is_pulse_front(v2, 400)
    v3 = _snapshot(1000, 400, pulse_at=300, pulse=0.5, tail=2e-6)  # above 1e-6: the edge moves
    assert leading_pulse(v3, 400)[0] == 301


def test_gamma_only_for_pulse_fronts():
    """Pulses of height 0.8 (n_f / 100)^-1/2 at n_f = 100, 400, 1600: gamma = -1/2 exactly;
    the same fronts as small precursors ahead of a unit core: gamma is NaN."""
    N, n0 = 4000, 2000
    nfs = [100, 400, 1600]
    pulses = np.array([[_snapshot(N, n0, core=0.1, pulse_at=r, pulse=0.8 * (r / 100) ** -0.5)
                        for r in nfs]])
    f = fronts(pulses, n0)
    np.testing.assert_array_equal(f["front_position"][1][0], nfs)
    np.testing.assert_allclose(f["front_amplitude"][1][0], [0.8, 0.4, 0.2], rtol=1e-15)
    assert f["front_is_pulse"][1].tolist() == [[1, 1, 1]]
    assert f["gamma"][1][0] == pytest.approx(-0.5, abs=1e-12)
    weak = np.array([[_snapshot(N, n0, core=1.0, pulse_at=r, pulse=1e-3 * (r / 100) ** -0.5)
                      for r in nfs]])
    g = fronts(weak, n0)
    np.testing.assert_array_equal(g["front_position"][1][0], nfs)
    assert g["front_is_pulse"][1].tolist() == [[0, 0, 0]]
    assert np.isnan(g["gamma"][1][0])


# -- eta ------------------------------------------------------------------------------------------

def test_eta_beyond_the_core_and_inner_fit():
    """<h> = r^-5/2 for r >= 40 and flat (40^-5/2) inside: the fit from r >= 100 returns 5/2 to
    rounding; the inner fit from r >= 10 includes the flat core and comes out well below."""
    r = np.arange(-3000, 3001)
    h = np.where(np.abs(r) >= 40, np.abs(np.maximum(np.abs(r), 1)) ** -2.5, 40.0 ** -2.5)
    h = h / h.sum()
    fits = profile_fits(r, h[None, :], np.array([10000.0]), AnalysisParams())
    assert fits["eta"][1][0] == pytest.approx(2.5, abs=1e-10)
    assert fits["eta_inner"][1][0] < 2.3
    assert fits["eta_r_max"][1][0] == 2500.0
    assert AnalysisParams().eta_min == 100.0 and AnalysisParams().eta_inner_min == 10.0
