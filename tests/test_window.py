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
