"""The same numbers on every x86-64 machine: the chain's powers are the C library's scalar pow
(not numpy's CPU-dispatched power), the tangent's norm is a fixed-order sum (not BLAS), and
numba compiles no fused multiply-add and no reordered sum, so that a run made with numpy's
baseline code paths, numba's generic CPU and OpenBLAS's oldest kernels is the native run's,
bit for bit."""

import math
import os
import subprocess
import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest
import yaml

from conftest import small_spec
from granular_cli import run, spec_from_dict
from granular_cli.chain import HERTZ, HERTZ_F0, build_chain, powers

ROOT = Path(__file__).resolve().parent.parent


def test_the_powers_of_hand_computable_chains():
    # alpha = 1: every radius is R~, a_n = 1: delta = 1, K = 1/4, A = 1/6, m = 1
    c = build_chain(np.ones(5), 1.0, HERTZ)
    assert np.all(c.delta[1:] == 1.0) and np.all(c.K[1:] == 0.25)
    assert np.all(c.A[1:] == 1.0 / 6.0) and np.all(c.invm[1:-1] == 1.0)
    # radii 64 R~ (alpha = 1): a = 8, a^(2/3) with the double 2/3 = 0.66666666666666663 is
    # 4 * 8^(-3.7e-17) = 4 - 3.1e-16, whose nearest double is 4 - 2^-51; 1/64^3 exactly
    c = build_chain(np.full(4, 64.0), 1.0, HERTZ)
    assert np.all(c.invdelta[1:] == 4.0 - 2.0 ** -51) and np.all(c.K[1:] == 1.0 - 2.0 ** -53)
    assert np.all(c.invm[1:-1] == 2.0 ** -18)
    # F = 0: no overlaps
    c = build_chain(np.full(4, 64.0), 1.0, HERTZ_F0)
    assert np.all(c.delta == 0.0) and np.all(c.invdelta == 0.0)


@pytest.mark.parametrize("radii,alpha", [((1.0, 1.7), 2.0), ((2.9, 1.05), 3.0),
                                         ((9.5, 1.0), 10.0), ((1.3, 1.31), 1.5)])
def test_delta_K_and_A_are_within_an_ulp_of_the_exact_values(radii, alpha):
    """A, delta, K of one contact against mpmath at 200 bits from the same normalized radii
    r = R_n / R~ (docs/MODEL.md §2): a = sqrt(2 r1 r2 / (r1 + r2)), A = a / 6,
    delta = a^(-2/3), K = a^(2/3) / 4; the double a carries a few roundings, each power adds
    half an ulp: within 3 ulp."""
    c = build_chain(np.array([radii[0], radii[1], radii[1]]), alpha, HERTZ)
    mpmath.mp.prec = 200
    r1, r2 = (mpmath.mpf(float(x / (0.5 * (alpha + 1.0)))) for x in radii)
    a = mpmath.sqrt(2 * r1 * r2 / (r1 + r2))
    third2 = mpmath.mpf(2) / 3
    exact = {"A": a / 6, "delta": a ** -third2, "K": a ** third2 / 4, "invdelta": a ** third2}
    for name, want in exact.items():
        got = getattr(c, name)[1]
        assert abs(mpmath.mpf(got) - want) <= 3 * np.spacing(got), (name, got, float(want))


def test_the_powers_are_the_c_librarys_scalar_pow_element_by_element():
    x = 1.0 + np.random.default_rng(3).random(1000)
    got = powers(x, 2.0 / 3.0)
    assert all(g == math.pow(v, 2.0 / 3.0) for g, v in zip(got, x))
    assert powers(x.reshape(10, 100), -2.0 / 3.0).shape == (10, 100)


def _baseline_env():
    """numpy without its dispatched SIMD paths (the names it dispatches and this CPU has),
    numba's generic x86-64 target, OpenBLAS's oldest x86-64 kernels."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    off = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    env = dict(os.environ, NUMBA_CPU_NAME="generic", OPENBLAS_CORETYPE="Prescott",
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(off)
    return env, off


_SPECS = {  # the corrector (SABA2C) and the tangent map with its norms (SABA2)
    "saba2c": {"observe": {"profiles": {"times": [20.0, 40.0]},
                           "gaps": {"half_width": 30, "interval": 5.0}}},
    "tangent": {"integration.method": "SABA2",
                "observe": {"lyapunov": {}, "dvd": {"times": [20.0, 40.0]}}},
}


def test_a_run_on_baseline_code_paths_is_bit_identical_to_the_native_run(tmp_path):
    from test_checkpoints import same_data

    env, off = _baseline_env()
    files = {}
    for name, over in _SPECS.items():
        d = small_spec(**{"ensemble.realizations": 2, "integration.t_max": 40.0, **over})
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(d))
        files[name] = run(spec_from_dict(d), output=tmp_path / f"{name}_native.nc", n_jobs=1,
                          progress=False).path
    code = ("import sys, granular_cli as gc\n"
            "for name in sys.argv[1:]:\n"
            "    gc.run(gc.load_spec(name + '.yaml'), output=name + '_baseline.nc', n_jobs=1, "
            "progress=False)\n"
            "from numpy._core._multiarray_umath import __cpu_features__ as f\n"
            "import numba.core.config as c\n"
            f"print(c.CPU_NAME, [k for k in {off!r} if f.get(k)])\n")
    r = subprocess.run([sys.executable, "-c", code, *_SPECS], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["generic", "[]"], r.stdout  # nothing dispatched
    for name, native in files.items():
        same_data(native, tmp_path / f"{name}_baseline.nc")
