"""Integrating only the active region gives the same numbers as the whole chain, to the bit."""

import numpy as np
import pytest

from conftest import small_spec
from granular_cli import METHODS, Stepper, make_chain, run_realization, spec_from_dict
from granular_cli.initial import initial_state

CASES = [  # (model, precompression, kind, amplitude)
    ("hertz", True, "displacement", 1.0),
    ("hertz", True, "momentum", 10.0),  # gaps open
    ("hertz", False, "displacement", 1.0),  # F = 0
    ("hertz", False, "momentum", 1.0),
    ("harmonic", True, "displacement", 1.0),
]


def _both(**over):
    obs = {"profiles": {"times": [5.0, 40.0]}, "gaps": {"half_width": 5, "interval": 5.0},
           "velocities": {"times": [20.0], "realizations": [0]}}
    on = spec_from_dict(small_spec(**{**over, "integration.window": True, "observe": obs}))
    off = spec_from_dict(small_spec(**{**over, "integration.window": False, "observe": obs}))
    return run_realization(on, 0), run_realization(off, 0)


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("model,precompression,kind,amplitude", CASES)
def test_window_output_is_bit_identical(method, model, precompression, kind, amplitude):
    a, b = _both(**{"model": model, "chain.precompression": precompression,
                    "excitation.kind": kind, "excitation.amplitude": amplitude,
                    "integration.method": method, "chain.N": 600, "integration.t_max": 40.0})
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("site", [None, 1, 3])
def test_window_reaching_the_walls_is_bit_identical(method, site):
    """N = 60 to t = 200: the front crosses the chain several times; also next to a wall."""
    a, b = _both(**{"chain.N": 60, "integration.t_max": 200.0, "integration.method": method,
                    "excitation.site": site, "excitation.amplitude": 3.0})
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_window_grows_with_the_front_and_stays_small():
    spec = spec_from_dict(small_spec(**{"chain.N": 4000, "excitation.amplitude": 1.0}))
    chain = make_chain(spec, 0)
    u, p = initial_state(spec, chain)
    st = Stepper(chain, "SABA2C", 0.1, window=True, start=spec.site)
    st.advance(u, p, 1000)  # t = 100: the linear front is ~50 sites out
    lo, hi = st.window
    nz = np.flatnonzero((u != 0) | (p != 0))
    assert lo < nz.min() and hi > nz.max()  # the window covers every moving site
    assert hi - lo < 1000  # and only a fraction of the chain


def test_window_needs_its_start():
    """The window grows only from its start: without one (or with one off the chain) an
    excitation elsewhere would never be integrated, so the Stepper refuses."""
    chain = make_chain(spec_from_dict(small_spec(**{"chain.N": 41})), 0)
    with pytest.raises(ValueError, match="needs start, the excited bead"):  # says what it is
        Stepper(chain, "ABA2", 0.1, window=True)
    for bad in (0, 42, -1):
        with pytest.raises(ValueError, match="start"):
            Stepper(chain, "ABA2", 0.1, window=True, start=bad)
    assert list(Stepper(chain, "ABA2", 0.1, window=True, start=41).window) == [41, 41]
    assert list(Stepper(chain, "ABA2", 0.1).window) == [1, 41]  # no window: no start needed


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("kind", ["displacement", "momentum"])
def test_window_started_off_centre_is_bit_identical(method, kind):
    """Excitation at bead 3 of N = 41 (the centre is 21): the window started there gives the
    whole chain's u and p to the bit, after the front has reached both walls."""
    spec = spec_from_dict(small_spec(**{"chain.N": 41, "excitation.site": 3,
                                        "excitation.kind": kind, "excitation.amplitude": 2.0}))
    chain = make_chain(spec, 0)
    u0, p0 = initial_state(spec, chain)
    assert np.flatnonzero((u0 != 0) | (p0 != 0)).tolist() == [3]
    on, off = Stepper(chain, method, 0.1, window=True, start=3), Stepper(chain, method, 0.1)
    (ua, pa), (ub, pb) = (u0.copy(), p0.copy()), (u0.copy(), p0.copy())
    for _ in range(4):  # t = 80 in four calls: the window is kept between them
        on.advance(ua, pa, 200)
        off.advance(ub, pb, 200)
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(pa, pb)
    assert list(on.window) == [1, 41]
    assert np.count_nonzero(ua[1:-1]) == 41  # every bead moved
