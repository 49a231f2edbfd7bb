#!/usr/bin/env python
"""Mutation check of the physics: the force kernels, the observables, the normalization.

For each mutation below (a file, an old text that must occur exactly once, the new text, a
description), copy the package ``granular_cli/``, ``tests/``, ``scripts/`` and
``pyproject.toml`` to a fresh temporary folder, apply that one mutation, and run the tests that pin the physics
(``python -m pytest -q -x`` in the copy's folder, so that the copy's package is imported) with
a per-mutation timeout and a fresh numba cache (``GRANCHAIN_CACHE_DIR``, see
granular_cli/_numba_cache.py), so that no compiled kernel of another mutation is ever reused.
A mutation is KILLED when the tests fail (or time out), SURVIVED when they pass.  The exit
code is 1 if any mutation survived (or a mutation's old text is not found exactly once), else 0.

    python scripts/mutation_check.py                 # every mutation, the default tests
    python scripts/mutation_check.py -k center -j 2  # the mutations whose description has 'center'
    python scripts/mutation_check.py --from 70 --tests tests/test_tangent.py   # numbers 70 ..
    python scripts/mutation_check.py --list
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

DEFAULT_TESTS = ("tests/test_observables_hand.py", "tests/test_reference_dop853.py",
                 "tests/test_forces.py", "tests/test_normalization.py",
                 "tests/test_gaps_fronts.py", "tests/test_tangent.py",
                 "tests/test_window.py", "tests/test_fput.py", "tests/test_modes.py",
                 "tests/test_mode_sites.py", "tests/test_beads.py", "tests/test_drive.py",
                 "tests/test_gali.py", "tests/test_reference_scenes.py",
                 # the driver's groups (test_engines.py's other tests read docs/DESIGN.md,
                 # which the copy does not carry)
                 "tests/test_engines.py::test_an_engine_of_batch_3_advances_the_realizations_"
                 "side_by_side_bit_for_bit",
                 "tests/test_engines.py::test_realizations_side_by_side_stop_and_resume_bit_"
                 "for_bit",
                 "tests/test_engines.py::test_a_grouped_run_stopped_by_sigterm_saves_each_state_"
                 "and_resumes_bit_for_bit",
                 "tests/test_engines.py::test_a_failing_realization_of_a_group_is_raised_after_"
                 "the_others_are_saved",
                 "tests/test_engines.py::test_jobs_advance_the_state_and_the_set_as_advance_does")
#: the tests of a mutation of the analysis package (its reducers and comparisons)
ANALYSIS_TESTS = ("tests/test_gaps_fronts.py", "tests/test_tangent.py", "tests/test_analysis.py",
                  "tests/test_analysis_driver.py", "tests/test_modes.py", "tests/test_gali.py",
                  # the scenes' reducers (test_drive.py's others run whole chains)
                  "tests/test_drive.py::test_the_transmission_is_the_rms_of_each_wall_s_late_"
                  "force",
                  "tests/test_drive.py::test_the_energy_kept_is_h_over_h0_and_a_driven_chain_"
                  "has_none")


def tests_for(path: str, given=None) -> tuple:
    """The tests run on a mutation of ``path``: those given, else the analysis tests for the
    analysis package and the physics tests (DEFAULT_TESTS) for the rest."""
    if given:
        return tuple(given)
    return ANALYSIS_TESTS if path.startswith("granular_cli/analysis/") else DEFAULT_TESTS

F, O, C, E, S = ("granular_cli/numerics/forces.py", "granular_cli/numerics/measures.py",
                 "granular_cli/physics/build.py", "granular_cli/physics/initial.py",
                 "granular_cli/interface/spec.py")
ST = "granular_cli/numerics/stepper.py"
#: the deviation vectors (one; a set kept orthonormal: GALI, SALI, the spectrum) and their row
TG, OA, AA = ("granular_cli/numerics/tangents.py", "granular_cli/observe/gali.py",
              "granular_cli/analysis/gali.py")
#: the observables, one module each
OB, OS, OP, OG, OL = (f"granular_cli/observe/{m}.py"
                      for m in ("base", "series", "profiles", "gaps", "lyapunov"))
I = "granular_cli/numerics/integrators.py"
#: mode space: the modes, their observables, their analysis (tests/test_modes.py)
M, OM, AM = ("granular_cli/physics/modes.py", "granular_cli/observe/modes.py",
              "granular_cli/analysis/modes.py")
#: excitations chosen in mode space (tests/test_mode_sites.py)
X, OX = "granular_cli/physics/excite.py", "granular_cli/observe/excitation.py"
R = "granular_cli/ensemble/realization.py"
#: the contact laws, one module each (physics/laws/: per-contact force, force and stiffness,
#: energy, compiled into forces.py's loops)
LH, LA, L3, L4 = (f"granular_cli/physics/laws/{m}.py"
                  for m in ("hertz", "harmonic", "fput3", "fput4"))
#: the chain's arrays: FPUT coefficients (physics/chain.py), contact arrays from the Hertz
#: factors (physics/assemble.py), the beads' r, a_n and 1/m (physics/beads/radii.py)
PC, PA, PB = ("granular_cli/physics/chain.py", "granular_cli/physics/assemble.py",
              "granular_cli/physics/beads/radii.py")
#: the analysis package, one module each: fronts, context (AnalysisParams), gaps, chaos, paired,
#: profiles, summary, reduce
AF, AX, AG, AC, AP, APR, AS, AR = (
    f"granular_cli/analysis/{m}.py"
    for m in ("fronts", "context", "gaps", "chaos", "paired", "profiles", "summary", "reduce"))

ASC = "granular_cli/analysis/scene.py"

#: (file, old text, new text, description)
MUTATIONS = [
    # -- six classic slips: an index, a criterion, a factor ------------------------------------
    (OB, "energy_moments(self.E, self.n0, 1, self.chain.N)",
        "energy_moments(self.E, self.n0 + 1, 1, self.chain.N)", "classic: m2 about n0 + 1"),
    (OS, 'out["center_energy"][j] = obs.E[obs.n0] / esum',
        'out["center_energy"][j] = obs.E[obs.n0 + 1] / esum',
        "classic: center_energy read at n0 + 1"),
    (O, "(chain.delta[contacts] + x < 0.0)", "(x < 0.0)", "classic: gap criterion ignores delta"),
    (F, "out[n] = 0.5 * p[n] * p[n] * invm[n] + 0.5 * (vl + vr)",
        "out[n] = 0.5 * p[n] * p[n] * invm[n] + vl", "classic: E_n takes the whole left contact"),
    (S, "return max(1, self.chain.N // 2)", "return max(1, self.chain.N // 3)",
        "classic: default site N//3"),
    (LH, "return A * x * s, 1.5 * A * s", "return A * x * s, 1.0 * A * s",
        "classic: F = 0 stiffness of the loop kernel x 2/3"),
    # -- physics/laws/hertz.py: the exact-rest Hertz force g(y) -------------------------------
    (LH, "y = max(y, -1.0)", "y = max(y, -0.9)", "g: gap clamp at -0.9 instead of -1"),
    (LH, "r = d * (d + 2.0) - y", "r = d * (d + 2.0) + y", "g: Newton residual sign"),
    (LH, "return d * ((d + 3.0) * d + 3.0), s", "return d * ((d + 3.0) * d + 2.0), s",
        "g: (1+d)^3 - 1 factor 3 -> 2"),
    (LH, "return d * ((d + 3.0) * d + 3.0), s", "return d * ((d + 3.0) * d + 3.0), d",
        "g_and_root returns d instead of s (stiffness factor)"),
    # -- the per-contact kernels (physics/laws/: force is the kick's, force_stiffness the
    # corrector's and the tangent map's) and forces.py's loops over them ---------------------
    (LH, "return _SIXTH * g_and_root(x * invdelta)[0]",
        "return _SIXTH * g_and_root(-x * invdelta)[0]", "kick force F>0: sign of x"),
    (LH, "return _SIXTH * g_and_root(x * invdelta)[0]",
        "return 0.25 * g_and_root(x * invdelta)[0]", "kick force F>0: 1/6 -> 1/4"),
    (LH, "return _SIXTH * g_and_root(x * invdelta)[0]",
        "return _SIXTH * g_and_root(x)[0]", "kick force F>0: forgotten 1/delta"),
    (LH, "return A * x * math.sqrt(x)", "return A * x", "kick force F=0: x^(3/2) -> x"),
    (LH, "x = max(x, 0.0)\n    return A * x * math.sqrt(x)",
        "x = abs(x)\n    return A * x * math.sqrt(x)",
        "kick force F=0: a gap pushes (no [x]_+)"),
    (F, "c[i] = _ha_c(u[i - 1] - u[i], ", "c[i] = _ha_c(u[i - 1] + u[i], ",
        "kick force harmonic: u_{n-1} + u_n"),
    (LH, "return _SIXTH * g, 0.25 * s * invdelta", "return 0.25 * g, 0.25 * s * invdelta",
        "corrector force F>0: 1/6 -> 1/4"),
    (LH, "return _SIXTH * g, 0.25 * s * invdelta", "return _SIXTH * g, 0.25 * s",
        "stiffness F>0: forgotten 1/delta"),
    (LH, "return _SIXTH * g, 0.25 * s * invdelta", "return _SIXTH * g, 0.25 * invdelta",
        "stiffness F>0: sqrt(1+y) dropped (gaps stiff)"),
    (LH, "return _SIXTH * g, 0.25 * s * invdelta",
        "return _SIXTH * g, (1.0 / 6.0) * s * invdelta", "stiffness F>0 x 2/3"),
    (LH, "return A * x * s, 1.5 * A * s", "return A * x, 1.5 * A * s",
        "corrector force F=0: x^(3/2) -> x"),
    (LA, "return K * x, K\n", "return K * x, 1.5 * K\n", "stiffness harmonic x 3/2"),
    (F, "pi = pp[i] + h * (cc[i] - cc[i + 1])", "pi = pp[i] - h * (cc[i] - cc[i + 1])",
        "kick (fused): sign"),
    (F, "pp[i] += h * (cc[i] - cc[i + 1])", "pp[i] += h * (cc[i - 1] - cc[i])",
        "kick (unfused): contacts shifted by one"),
    (F, "uu[i] += hd * pi * mm[i]\n    else:\n        for i in range(1, uu.size - 1):",
        "uu[i] += hd * pi\n    else:\n        for i in range(1, uu.size - 1):",
        "kick's fused drift: p instead of p/m"),
    (F, "uu[i] += h * pp[i] * mm[i]", "uu[i] += h * pp[i]", "drift: p instead of p/m"),
    (F, "w[i] = (c[i] - c[i + 1]) * invm[i]", "w[i] = (c[i] - c[i + 1])",
        "corrector: w = f instead of M^-1 f"),
    (F, "pi = pp[i] - h3 * (", "pi = pp[i] + h3 * (", "corrector (fused): sign"),
    (F, "pp[i] -= h3 * (kk[i] * (ww[i] - ww[i - 1]) + kk[i + 1] * (ww[i] - ww[i + 1]))",
        "pp[i] -= h3 * (kk[i] * (ww[i] - ww[i - 1]) + kk[i] * (ww[i] - ww[i + 1]))",
        "corrector (unfused): k_n for k_{n+1}"),
    (F, "pi = pp[i] - h3 * (kk[i] * (ww[i] - ww[i - 1]) + kk[i + 1] * (ww[i] - ww[i + 1]))",
        "pi = pp[i] - h3 * (kk[i] * (ww[i] - ww[i - 1]) + kk[i + 1] * (ww[i] + ww[i + 1]))",
        "corrector (fused): w_n + w_{n+1}"),
    # -- the contact energies (physics/laws/) and the bead energies (forces.py; Eq. 3, 4) ------
    (LH, "(((s + 2.0) * s + 3.0) * s + 1.5)", "(((s + 2.0) * s + 3.0) * s + 1.0)",
        "V F>0: 3/2 -> 1"),
    (LH, "return delta / 15.0 * sm1", "return delta / 10.0 * sm1", "V F>0: delta/15 -> delta/10"),
    (LH, "return -delta / 15.0 - x * _SIXTH", "return -delta / 15.0 + x * _SIXTH",
        "V F>0 in a gap: sign of x/6"),
    (LH, "return 0.4 * A * x * x * math.sqrt(x)", "return 0.6 * A * x * x * math.sqrt(x)",
        "V F=0: 2/5 -> 3/5"),
    (LA, "return 0.5 * K * x * x", "return K * x * x", "V harmonic: missing 1/2"),
    (F, "out[n] = 0.5 * p[n] * p[n] * invm[n] + 0.5 * (vl + vr)",
        "out[n] = p[n] * p[n] * invm[n] + 0.5 * (vl + vr)", "E_n: kinetic energy without 1/2"),
    (F, "vl = contact_energy(model, u[lo - 1] - u[lo], A[lo]",
        "vl = contact_energy(model, u[lo] - u[lo - 1], A[lo]", "E_n: sign of x of contact lo"),
    (F, "vr = contact_energy(model, u[n] - u[n + 1], A[n + 1]",
        "vr = contact_energy(model, u[n] - u[n + 1], A[n]", "E_n: A of contact n for n + 1"),
    # -- measures.py: the kernels of the observables ---------------------------------------------
    (O, "d = n - n0\n", "d = n - n0 - 1\n", "energy_moments: m2 about n0 + 1"),
    (O, "sx += d * d * e", "sx += abs(d) * e", "energy_moments: |n - n0| for (n - n0)^2"),
    (O, "s2 += e * e", "s2 += e", "energy_moments: sum h instead of sum h^2"),
    (O, "return s, sx / s, s * s / s2", "return s, sx / s, s / s2",
        "energy_moments: P without the normalization"),
    (O, "h += 0.5 * p[n] * p[n] * invm[n]", "h += p[n] * p[n] * invm[n]",
        "hamiltonian: kinetic energy without 1/2"),
    (O, "for c in range(lo, hi + 2):", "for c in range(lo, hi + 1):",
        "hamiltonian: right wall contact left out"),
    (O, "x = u[contacts - 1] - u[contacts]", "x = u[contacts] - u[contacts - 1]",
        "gap_open: sign of x"),
    (O, "(chain.delta[contacts] + x < 0.0)", "(chain.delta[contacts] + x <= 0.0)",
        "gap_open: touching counts as open"),
    (O, "(chain.delta[contacts] + x < 0.0)", "(chain.delta[contacts - 1] + x < 0.0)",
        "gap_open: delta of the contact to the left"),
    (O, "return p * chain.invm", "return p", "velocities: p instead of p/m"),
    (O, "out, 1, chain.N)", "out, 1, chain.N - 1)", "energies: last bead left out"),
    # -- the normalization (docs/MODEL.md §2): physics/beads/radii.py, physics/assemble.py -----
    (PB, "/ (0.5 * (alpha + 1.0))  # R_n / R~", "/ (alpha + 1.0)  # R_n / R~",
        "chain: R~ = (alpha+1) R instead of (alpha+1) R / 2"),
    (PB, "np.sqrt(2.0 * r[:-1] * r[1:] / (r[:-1] + r[1:]))",
        "np.sqrt(r[:-1] * r[1:] / (r[:-1] + r[1:]))", "chain: a_n without the 2 (R~/2)"),
    (PA, "A = a / 6.0", "A = a / 4.0", "chain: A' = a/4"),
    (PA, "K[1:] = a23 / 4.0", "K[1:] = a23 / 6.0",
        "chain: K' = a^(2/3)/6 (x 2/3)"),
    (PA, "delta[1:] = powers(a[1:], -2.0 / 3.0)", "delta[1:] = powers(a[1:], -1.0 / 3.0)",
        "chain: delta' = a^(-1/3)"),
    (PA, "invdelta[1:] = a23", "invdelta[1:] = powers(a[1:], 1.0 / 3.0)",
        "chain: 1/delta' = a^(1/3)"),
    (PB, "1.0 / powers(r, 3.0)", "1.0 / powers(r, 2.0)", "chain: m' = r^2"),
    (LA, "form=Form(CODE, force, force_stiffness, energy),",
        "form=Form(CODE, force, force_stiffness, energy, overlap=False),",
        "chain: harmonic chain without delta (the harmonic form does not carry the overlap)"),
    # -- initial.py and observe/: the initial state and the profiles ---------------------------
    (X, "p[n0] = a / chain.invm[n0]", "p[n0] = a", "initial state: momentum p = u-dot"),
    (OP, 'out["energy_profile"][j] = obs.E / obs.E.sum()', 'out["energy_profile"][j] = obs.E',
        "energy profile not normalized"),
    # -- the gap watch, the t = 0 gaps, the front, eta -------------------------------------------
    (I, "watch_gaps(u, delta, watch_lo, first_open, step0 + (i - 1) // per, lo, hi + 1)",
        "watch_gaps(u, delta, watch_lo, first_open, step0 + (i - 1) // per + 1, lo, hi + 1)",
        "gap watch: step numbered one late"),
    (I, "if kind == KICK and first_open.size > 0:", "if kind == DRIFT and first_open.size > 0:",
        "gap watch: at the drifts instead of the kicks"),
    (I, "if delta[n] + u[n - 1] - u[n] < 0.0:", "if u[n - 1] - u[n] < 0.0:",
        "gap watch: ignores delta"),
    (I, "            n = lo + j\n", "            n = lo + j + 1\n",
        "gap watch: contacts shifted by one"),
    (OG, "return np.r_[0, linear_steps(", "return np.r_[linear_steps(",
        "gap grid without t = 0"),
    (AF, "FRONT_THRESHOLD = 1e-6", "FRONT_THRESHOLD = 0.05", "front: the 0.05 threshold of 0.2"),
    (AF, "return bool(a[leading_pulse(v, n0)[1]] >= FRONT_PULSE_FRACTION * a.max())",
        "return bool(a[leading_pulse(v, n0)[1]] >= FRONT_THRESHOLD * a.max())",
        "pulse front: judged by the edge threshold"),
    (AF, "        if v.shape[1] >= 2 and pulse[a].all():",
        "        if v.shape[1] >= 2:", "gamma reported for precursor fronts"),
    (AX, "    eta_min: float = 100.0", "    eta_min: float = 10.0", "eta: headline fit over the core"),
    (AG, 'near = np.abs(ds["contact"].values - n0) <= GAP_NEAR',
        'near = np.abs(ds["contact"].values - n0) < GAP_NEAR',
        "gaps near n0: |n - n0| < 4 instead of <= 4"),
    # -- the tangent map, the Lyapunov and DVD rows, their analysis -----------------
    (F, "        ww[i] = kk[i] * (duu[i - 1] - duu[i])",
        "        ww[i] = kk[i] * (duu[i] - duu[i - 1])", "tangent kick: dc with the wrong sign"),
    (F, "            dpp[i] += h * (ww[i] - ww[i + 1])",
        "            dpp[i] += h * (ww[i] - ww[i - 1])", "tangent kick: wrong neighbour (no fuse)"),
    (F, "            qi = dpp[i] + h * (ww[i] - ww[i + 1])",
        "            qi = dpp[i] + 0.5 * h * (ww[i] - ww[i + 1])", "tangent kick: half the step (fused)"),
    (F, "            duu[i] += hd * qi * mm[i]", "            duu[i] += hd * qi",
        "tangent fused drift: without 1/m"),
    (F, "            q = pp[i] + h * (cc[i] - cc[i + 1])  # the orbit's kick, as in kick",
        "            q = pp[i] - h * (cc[i] - cc[i + 1])  # the orbit's kick, as in kick",
        "kick with tangent (fused): the orbit's sign"),
    (F, "            pp[i] = pp[i] + h * (cc[i] - cc[i + 1])  # the orbit's kick, as in kick",
        "            pp[i] = pp[i] + h * (cc[i] - cc[i - 1])  # the orbit's kick, as in kick",
        "kick with tangent (unfused): the orbit's contacts shifted"),
    (I, "            drift(h, dev.du[j * size:(j + 1) * size], dev.dp[j * size:(j + 1) * size],",
        "            drift(0.5 * h, dev.du[j * size:(j + 1) * size], dev.dp[j * size:(j + 1) * size],",
        "tangent drift: half the step"),
    (I, "        if dev.du[i] != 0.0 or dev.dp[i] != 0.0:\n            return True",
        "        if False:\n            return True", "window ignores the deviation vector"),
    (TG, "            self.log_norm += math.log(n)", "            self.log_norm += math.log10(n)",
        "renormalization: log10 instead of ln"),
    (TG, "        if not self.SAFE[0] < n < self.SAFE[1]:", "        if False:",
        "no renormalization out of the safe range"),
    (OL, "        g /= np.sqrt(np.sum(g * g))", "        g /= np.sum(g * g)",
        "random w(0) not a unit vector"),
    (OL, '        out["lyapunov"][j] = ln / obs.t if obs.t > 0 else np.nan',
        '        out["lyapunov"][j] = ln / (obs.t + 1.0) if obs.t > 0 else np.nan',
        "Lambda divided by t + 1"),
    (OL, "        _, out[\"dvd_m2\"][j], out[\"dvd_participation\"][j] = energy_moments(xi, obs.n0, 1, N)",
        "        _, out[\"dvd_m2\"][j], out[\"dvd_participation\"][j] = energy_moments(xi, obs.n0 + 1, 1, N)",
        "DVD m2 about n0 + 1"),
    (O, "        sx += (n - n0) * E[n]", "        sx += (n - n0 + 1) * E[n]", "centroid shifted by one"),
    (AC, "CHAOS_SLOPE = -0.5", "CHAOS_SLOPE = -1.5", "chaos criterion: -1.5 (regular counted chaotic)"),
    (AC, "        sel = (x >= x[j] - 1.0 - FLOOR_SLACK) & (x <= x[j])",
        "        sel = (x >= x[j] - 0.5 - FLOOR_SLACK) & (x <= x[j])",
        "decade slope over half a decade"),
    (AC, "        while k > 0 and c[k - 1]:", "        while k > 1 and c[k - 1]:", "onset never the first judged time"),
    (I, '            raise ValueError("the corrector has no tangent map")', "            pass",
        "kernel guard: a corrector stage carries a vector"),
    (AP, "        - beta_curve(t, log10_m2_b[idx].mean(axis=0), points_per_decade, sm)[1]))",
        "        - beta_curve(t, log10_m2_b[(idx + 1) % idx.size].mean(axis=0), points_per_decade, sm)[1]))",
        "paired beta: the two ensembles resampled apart"),
    (AP, "    return x, beta_a - beta_b,", "    return x, beta_b - beta_a,",
        "paired beta: the difference reversed"),
    (AP, "    return x, beta_a - beta_b, lo, hi", "    return x, beta_a - beta_b, hi, lo",
        "paired beta: the band's ends swapped"),
    (AP, "    lo, hi = bootstrap_band(log10_m2_a.shape[0], params, lambda idx: (",
        "    lo, hi = bootstrap_band(log10_m2_a.shape[0], AnalysisParams(n_bootstrap=params.n_bootstrap, seed=params.seed), lambda idx: (",
        "paired beta: the band always 95%"),
    (AP, '"t_centered": float(10 ** x[kc])', '"t_centered": float(10 ** x[kc - 1])',
        "paired beta: t_c one grid point early"),
    (AP, '"diff_centered": float(d[kc])', '"diff_centered": float(d[-1])',
        "paired beta: the centred difference read at t_max"),
    (AP, "    ok = _not_blown_up(ds_a) & _not_blown_up(ds_b)", "    ok = _not_blown_up(ds_a) & True",
        "paired beta: the second run's blow-ups kept"),
    (AP, "    ok = _not_blown_up(ds_a) & _not_blown_up(ds_b)", "    ok = _not_blown_up(ds_a) | True",
        "paired beta: no blow-up left out"),
    (AP, "differ = np.flatnonzero(known & (ha != hb))",
        "differ = np.flatnonzero(known & (ha != ha))",
        "paired beta: the chains not compared (the second run's chain hashes ignored)"),
    # -- the narrow eta flag and the provenance of an analysis (tests/test_analysis_driver.py) --
    (APR, "r.max() < ETA_NARROW_FACTOR * r.min())", "r.max() <= ETA_NARROW_FACTOR * r.min())",
        "eta narrow: a factor of exactly 2 counted narrow"),
    (APR, "r.max() < ETA_NARROW_FACTOR * r.min())", "r_max < ETA_NARROW_FACTOR * r_min)",
        "eta narrow: judged on the nominal range, not on the sites fitted"),
    (AS, "                   if f]", "                   if True]",
        "eta narrow: the summary warns at every profile time"),
    (AR, 'f"{before}\\n{line}" if before else line', "line", "history: the run's lines dropped"),
    # -- the paired <P>* and Lambda ------------------------------------------------------------
    (AP, "    d = a - b\n", "    d = b - a\n", "paired <P>*: the difference reversed"),
    (AP, "0.5 * t[-1], t[-1])", "0.25 * t[-1], t[-1])", "paired <P>*: averaged from t_max / 4"),
    (AP, "np.log10(la[pos]), np.log10(lb[pos])", "np.log(la[pos]), np.log(lb[pos])",
     "paired Lambda: natural logarithm"),
    # -- the FPUT laws (docs/MODEL.md §7; tests/test_fput.py) -----------------------------------
    (PC, "K3 = K * invdelta / 4.0", "K3 = K * invdelta / 6.0", "fput: K3 = K2/(6 delta) (1/4)"),
    (PC, "K4 = -(K * invdelta * invdelta) / 24.0", "K4 = -(K * invdelta * invdelta) / 16.0",
        "fput: K4 = -K2/(16 delta^2) (1/24)"),
    (PC, "K4 = -(K * invdelta * invdelta) / 24.0", "K4 = (K * invdelta * invdelta) / 24.0",
        "fput: K4 with the wrong sign"),
    (PC, "K4 = -(K * invdelta * invdelta) / 24.0", "K4 = -(K * invdelta) / 24.0",
        "fput: K4 with one 1/delta"),
    (C, "return laws.law(model).code(precompression)",
        'return laws.law({"fput3": "fput4", "fput4": "fput3"}.get(model, model)).code(precompression)',
        "fput: model names swapped (model_code maps each FPUT name to the other's code)"),
    (S, "return law(self.model)",
        'return law({"fput3": "fput4", "fput4": "fput3"}.get(self.model, self.model))',
        "fput: model names swapped where runs take their law (spec.law, make_chain's form)"),
    (L3, "form=Form(CODE, force, force_stiffness, energy),",
        "form=Form(CODE, force, force_stiffness, energy, overlap=False),",
        "fput: chain built without the precompression (fput3's form does not carry the overlap)"),
    (L4, "form=Form(CODE, force, force_stiffness, energy),",
        "form=Form(CODE, force, force_stiffness, energy, overlap=False),",
        "fput: chain built without the precompression (fput4's form does not carry the overlap)"),
    (L3, "return x * (K + K3 * x)\n", "return x * (K - K3 * x)\n",
        "fput3 kick force: sign of K3"),
    (L4, "return x * (K + x * (K3 + K4 * x))\n", "return x * (K + x * (K3 - K4 * x))\n",
        "fput4 kick force: sign of K4"),
    (L4, "return x * (K + x * (K3 + K4 * x))\n", "return x * (K + x * K3)\n",
        "fput4 kick force: no K4 term"),
    (L3, "return x * (K + K3 * x), K", "return x * K, K",
        "fput3 corrector force: no K3 term"),
    (L4, "return x * (K + x * (K3 + K4 * x)), K", "return x * (K + x * K3), K",
        "fput4 corrector force: no K4 term"),
    (L3, "K + 2.0 * K3 * x", "K + 1.0 * K3 * x", "fput3 stiffness: 2 K3 -> K3"),
    (L4, "K + x * (2.0 * K3 + 3.0 * K4 * x)", "K + x * (1.0 * K3 + 3.0 * K4 * x)",
        "fput4 stiffness: 2 K3 -> K3"),
    (L4, "K + x * (2.0 * K3 + 3.0 * K4 * x)", "K + x * (2.0 * K3 + 1.0 * K4 * x)",
        "fput4 stiffness: 3 K4 -> K4"),
    (L3, "return x * x * (0.5 * K + x * K3 / 3.0)", "return x * x * (0.5 * K + x * K3 / 2.0)",
        "fput3 energy: K3/3 -> K3/2"),
    (L4, "(K3 / 3.0 + 0.25 * K4 * x))", "(K3 / 2.0 + 0.25 * K4 * x))", "fput4 energy: K3/3 -> K3/2"),
    (L4, "(K3 / 3.0 + 0.25 * K4 * x))", "(K3 / 3.0 + 0.5 * K4 * x))", "fput4 energy: K4/4 -> K4/2"),
    (L4, "return x * x * (0.5 * K + x * (K3", "return x * x * (1.0 * K + x * (K3",
        "fput4 energy: K2/2 -> K2"),
    (F, "    elif model == FPUT3:\n        return _f3_v(", "    elif model == FPUT4:\n        return _f3_v(",
        "fput energy: dispatch (fput4 takes fput3's, fput3 the harmonic)"),
    (F, "    elif model == FPUT3:\n        for i in range(1, m):\n            c[i] = _f3_c(",
        "    elif model == FPUT4:\n        for i in range(1, m):\n            c[i] = _f3_c(",
        "fput kick force: dispatch"),
    (F, "K[a:b], K3[a:b], K4[a:b], cc)", "K[a:b], K3[a:b], K3[a:b], cc)",
        "fput kick: K3 passed for K4"),
    (F, "K[n + 1], K3[n + 1], K4[n + 1])", "K[n + 1], K3[n + 1], K3[n + 1])",
        "fput bead energies: K3 for K4"),
    (O, "K[c], K3[c],\n                            K4[c])", "K[c], K3[c],\n                            K3[c])",
        "fput hamiltonian: K3 for K4"),
    ("granular_cli/numerics/stability.py", "chain.K, chain.K3, chain.K4, c, k)",
        "chain.K, chain.K3, chain.K3, c, k)", "fput stability stiffness: K3 for K4"),
    (S, "self.law.form_for(self.chain.precompression)",
        'self.law.form_for(self.chain.precompression or self.model in ("fput3", "fput4"))',
        "fput spec: F = 0 accepted (the law's form_for asked with precompression for FPUT)"),
    # -- the wall zone (docs: within 5 beads of either wall) ------------------------------------
    ("granular_cli/observe/walls.py", "WALL_SITES = 5", "WALL_SITES = 4",
     "walls: a zone of 4 beads (the documented 5 pinned by a bead at its edge)"),
    # -- the window's start -------------------------------------------------------------------
    (ST, "            if start is None:\n", "            if False:\n",
     "window: a missing start is not refused"),
    (ST, "                    or not 1 <= start <= n:", "                    or not 0 <= start <= n:",
     "window: a start at the wall is accepted"),
    # -- mode space: the spectrum, the projection, the entropy, the initial state -------------
    (M, "e = -K[2:-1] * np.sqrt(", "e = -K[1:-2] * np.sqrt(",
     "modes: D's off-diagonal takes contact n, not n + 1"),
    (M, "        closer = g < best\n", "        closer = g > best\n",
     "modes: the twist where |gamma| is largest"),
    (M, "    P = 1.0 / np.sum(w * w, axis=0)", "    P = 1.0 / np.sum(w * w * w, axis=0)",
     "modes: participation from v^6"),
    (M, "ell = np.sqrt(2.0 * np.sum(", "ell = np.sqrt(np.sum(",
     "modes: localization length without the factor sqrt 2"),
    (M, "Q = self.V.T @ (self.sqrt_m * u[1:-1])", "Q = self.V.T @ (self.inv_sqrt_m * u[1:-1])",
     "modes: projection of u weighted by M^-1/2"),
    (M, "Pi = self.V.T @ (self.inv_sqrt_m * p[1:-1])", "Pi = self.V.T @ (self.sqrt_m * p[1:-1])",
     "modes: projection of p weighted by M^1/2"),
    (M, "Q = self.V.T @ (self.sqrt_m * u[1:-1])", "Q = self.V.T @ (self.sqrt_m * u[:-2])",
     "modes: projection of u shifted by one bead"),
    (M, "return 0.5 * (Pi * Pi + (self.omega * Q) ** 2)", "return 0.5 * (Pi * Pi + Q ** 2)",
     "modes: modal energy without omega^2"),
    (M, "return float(-np.sum(eps * np.log(eps)))", "return float(-np.sum(eps * np.log2(eps)))",
     "modes: entropy in bits"),
    (M, "    eps = E[E > 0] / total\n", "    eps = E[E > 0] / total ** 0\n",
     "modes: entropy of unnormalized energies"),
    (M, "return float(np.exp(S) / N)", "return float(np.exp(S))",
     "modes: xi without the 1/N"),
    (OM, 'out["mode_fraction"][j] = fraction_of_entropy(S, E.size)',
     'out["mode_fraction"][j] = fraction_of_entropy(S, 1)',
     "modes: the recorded xi without the 1/N"),
    (M, "phi[1:-1] = V[:, 0] * np.sqrt(chain.invm[1:-1])", "phi[1:-1] = V[:, 0]",
     "modes: initial state v_k, not M^-1/2 v_k"),
    (M, "return float(w[0]), phi / phi[big]", "return float(w[0]), phi / np.abs(phi[big])",
     "modes: initial state's largest entry not made positive"),
    # -- excitations chosen in mode space: the band share, the turn, the energy -------------
    (M, "share = ((w * lam[top]).sum(axis=1) / d[rows]", "share = (w.sum(axis=1) / d[rows]",
     "mode sites: a displacement's band share without omega^2"),
    (M, "select_range=(N - nb, N - 1),\n", "select_range=(N - nb + 1, N - 1),\n",
     "mode sites: the band without its lowest mode"),
    (M, "select_range=(N - nb, N - nb),", "select_range=(N - nb - 1, N - nb - 1),",
     "mode sites: the band one mode too wide"),
    (M, "        last, margin = share, 2 * margin\n", "        return share\n",
     "mode sites: the first sub-chain taken unchecked"),
    (M, 'best = level.max() if pick == "most" else level.min()',
     'best = level.min() if pick == "most" else level.max()',
     "mode sites: most and least swapped"),
    (M, "i = int(tied[np.argmin(np.abs(sites[tied] - centre))])", "i = int(tied[0])",
     "mode sites: of equal beads the first, not the nearest the centre"),
    (M, "        if (top.any() and last is not None\n", "        if (last is not None\n",
     "mode sites: shares settled on a sub-chain without a mode of the band"),
    (E, "np.roll(radii[1:-1], spec.site - turned[0])", "np.roll(radii[1:-1], turned[0] - spec.site)",
     "mode sites: the chain turned the wrong way"),
    (OX, "        n, share = chain.turned\n", "        share, n = chain.turned\n",
     "mode sites: the drawn bead and its share swapped in the record"),
    (X, "math.sqrt(2.0 * E * chain.invm[n0])", "math.sqrt(E * chain.invm[n0])",
     "mode sites: a kick's energy without the 1/2"),
    (X, "return total_energy(chain, a * u1, a * p1) - E", "return total_energy(chain, a * u1, u1) - E",
     "mode sites: the energy solved with the wrong momenta"),
    (S, 'if self.energy is not None and "amplitude" in self.model_fields_set:', "if False:",
     "mode sites: energy and amplitude both accepted"),
    (S, "not (1 <= N // 2 - ov.within and", "not (0 <= N // 2 - ov.within and",
     "mode sites: a stretch reaching the wall accepted"),
    (M, "return lo + int(np.argmin(np.abs(w - omega)))",
     "return lo + int(np.argmax(np.abs(w - omega)))", "modes: the farther of the two modes"),
    (R, "start=support(self.u, self.p))", "start=spec.site)",
     "modes: the window starts at n0, not on the initial state's support"),
    (AM, "level = XI_EQUIPARTITION * (1 - EQUIPARTITION_TOLERANCE)",
     "level = XI_EQUIPARTITION * (1 + EQUIPARTITION_TOLERANCE)",
     "modes: equipartition level above e^(gamma-1)"),
    (AM, "shares = E / E.sum(axis=2, keepdims=True)", "shares = E",
     "modes: mode energy shares not normalized"),
    (AM, "np.unique(np.asarray(ds[\"excited_mode\"].values)).size > 1)",
     "np.unique(np.asarray(ds[\"excited_mode\"].values)).size > 2)",
     "modes: shares by frequency only where three excited modes differ"),
    (AM, "binned_count[j] += np.isfinite(rows).sum(axis=0)", "binned_count[j] += 1",
     "modes: by frequency, a bin's mean over every realization, with a mode there or not"),
    (OX, "            a = u.max()", "            a = u.min()",
     "excitation_amplitude of a mode read from its smallest entry"),
    # -- kinds of chain (physics/beads/), the driven wall and the dashpots -----------------
    ("granular_cli/physics/beads/materials.py",
     "e_star = 1.0 / (compliance[:-1] + compliance[1:])",
     "e_star = 1.0 / (compliance[:-1] + compliance[:-1])",
     "beads: two materials' E* from one bead only"),
    ("granular_cli/physics/beads/materials.py", "a[1:] = (e_star / e_ref) * np.sqrt(2.0 * r_star)",
     "a[1:] = (e_star / e_ref) * np.sqrt(r_star)", "beads: R* against R~ instead of R~/2"),
    ("granular_cli/physics/beads/spread.py", "return Beads(np.full(N + 2, mean), b.invm,",
     "return Beads(np.full(N + 2, mean), np.ones(N + 2),", "beads: masses kind with mean masses"),
    ("granular_cli/physics/beads/layouts.py", "t = _of_kinds(pattern[np.arange(N) % pattern.size]",
     "t = _of_kinds(pattern[(np.arange(N) + 1) % pattern.size]",
     "beads: periodic pattern starting from its second kind"),
    (I, "out[j] = out[j - 1] + (coefs[j - 1] if kinds[j - 1] == DRIFT else 0.0)",
     "out[j] = out[j - 1] + (coefs[j - 1] if kinds[j - 1] == KICK else 0.0)",
     "drive: stage times from the kicks' coefficients"),
    (I, "work[0] += h * scratch.c[1] * wall_motion(drive, t)[1]",
     "work[0] += h * scratch.c[1] * wall_motion(drive, t)[0]",
     "drive: the wall's work from its position, not its velocity"),
    ("granular_cli/physics/boundaries.py", "        r = math.sin(x) ** 2", "        r = math.sin(x)",
     "drive: ramp sin instead of sin^2"),
    (I, "    work[1] += h * g * lost", "    work[1] += 0.5 * h * g * lost",
     "dashpots: half the energy they take"),
    (I, "            rhs += 0.5 * h * prev_k * wall", "            rhs -= 0.5 * h * prev_k * wall",
     "dashpots: the driven wall's velocity with the wrong sign"),
    (R, "err = abs(H - self.E0 - W + D) / scale", "err = abs(H - self.E0 - W - D) / scale",
     "balance: the dissipated energy added, not subtracted"),
    (ST, "self.window[1] = max(int(self.window[1]), min(self.chain.N, 1 + margin))",
     "self.window[1] = self.window[1]", "drive: the window left at bead 1 before its first check"),
    (OX, "            a = u[spec.site]", "            a = u[spec.site + 1]",
     "excitation_amplitude of a displacement read beside n0"),
    # -- several deviation vectors: GALI, SALI, the Lyapunov spectrum ----------------------
    (F, "    for j in range(du.size // size):", "    for j in range(1):",
     "tangent kick: only the first of several vectors"),
    (F, "        duu, dpp = du[j * size + a:j * size + b], dp[j * size + a:j * size + b]",
     "        duu, dpp = du[j * size + a:j * size + b], dp[a:b]",
     "tangent kick: every vector's dp from the first's"),
    (I, "    for i in range(n, dev.du.size, u.size):", "    for i in range(n, u.size, u.size):",
     "window looks at the first deviation vector only"),
    (ST, "            nxt = min(end, (step // every + 1) * every)", "            nxt = end",
     "tangent set: no orthonormalization between the driver's stops"),
    (TG, "                    du[j] -= r * du[i]\n", "                    du[j] += r * du[i]\n",
     "Gram-Schmidt: projection added to du"),
    (TG, "                C[i, j] = math.fsum(R[i, l] * self.C[l, j] for l in range(i, j + 1))",
     "                C[i, j] = math.fsum(R[i, l] * self.C[l, j] for l in range(i, j))",
     "accumulated R: the diagonal term left out"),
    (TG, "        log_diag = self.log_diag + logs", "        log_diag = self.log_diag + 0.5 * logs",
     "GALI: half of ln R_ii"),
    (TG, "            log_diag[j] -= log_n", "            log_diag[j] -= 0.0",
     "GALI: columns not normalized"),
    (TG, "        return float(np.sum(self.log_diag[:m]))", "        return float(np.sum(self.log_diag[:m - 1]))",
     "GALI_m: the m-th diagonal left out"),
    (TG, "        return math.exp(self.log_diag[1]) * math.sqrt(2.0 / (1.0 + c12))",
     "        return math.exp(self.log_diag[1]) * math.sqrt(1.0 / (1.0 + c12))",
     "SALI: sqrt(1 / (1 + |cos|))"),
    (TG, "        self.log_r += logs", "        self.log_r += 2 * logs", "spectrum: twice ln R_ii"),
    (TG, "        if not orthonormal:", "        if orthonormal:",
     "initial vectors: the angles counted when orthonormalized, and not when given"),
    (OA, "            du[j, n0 + j] = 1.0", "            du[j, n0 + j + 1] = 1.0",
     "sites: w_j on bead n0 + j"),
    (OA, "spawn(3)[2]", "spawn(2)[1]", "random W(0): observe.lyapunov's stream"),
    (OA, "            out[\"gali\"][j, i] = math.exp(ts.log_gali(m))",
     "            out[\"gali\"][j, i] = math.exp(ts.log_gali(m + 1))", "GALI_m recorded as GALI_m+1"),
    (OA, "        if k > 2 * N:", "        if k > 2 * N + 1:", "orders past 2N allowed"),
    (AA, "GALI_THRESHOLD = 1e-8", "GALI_THRESHOLD = 1e-6", "GALI criterion at 1e-6"),
    (AA, "    out[hit] = t[np.argmax(below[hit], axis=1)]",
     "    out[hit] = t[np.minimum(np.argmax(below[hit], axis=1) + 1, t.size - 1)]",
     "GALI chaos time one sample late"),
    (AA, "    m = float(np.median(np.where(np.isnan(times), np.inf, times)))",
     "    m = float(np.nanmedian(times))", "median time over the realizations that fell only"),
    (AA, "    return np.where(np.isnan(x), np.nan, np.maximum(y, LOG10_GALI_FLOOR))",
     "    return np.where(np.isnan(x), np.nan, y)", "log10 GALI without its floor"),
    # -- Kuwabara-Kono's viscoelastic contact -----------------------------------------------
    (I, "    return math.sqrt(max(delta[c] + u[c - 1] - u[c], 0.0))",
     "    return max(delta[c] + u[c - 1] - u[c], 0.0)", "Kuwabara-Kono: the overlap, not its root"),
    (ST, "        self._damping = np.array([g, 1.0 if opens else 0.0, 1.0 if root else 0.0],",
     "        self._damping = np.array([g, 1.0 if opens else 0.0, 0.0],",
     "Kuwabara-Kono: linear dashpots instead"),
    (I, "            lost += w * dv * dv", "            lost += dv * dv",
     "Kuwabara-Kono: the dissipated energy without the weights"),
    # -- the driver's groups for an engine of batch > 1 -------------------------------------
    (R, "                engine.advance([pending[i] for i in sorted(pending)])",
     "                engine.advance([pending[min(pending)]])",
     "side by side: only the first realization's advance handed to the engine"),
    ("granular_cli/ensemble/backends.py", "    size = max(1, int(engine_of(spec).batch))",
     "    size = 1", "groups of one whatever the engine's batch"),
    ("granular_cli/numerics/stepper.py", "            yield Job(*self._job(u, p, n, s))",
     "            yield Job(*self._job(u, p, n, step0))",
     "jobs: every call of a tangent set's split numbered from the first"),
    ("granular_cli/numerics/stepper.py", "                    for w in self.tangents:\n"
     "                        w.keep_safe()", "                    pass",
     "jobs: the tangent set not kept safe after each call"),
    ("granular_cli/ensemble/backends.py",
     "run_together(spec, {i: w.realization(i) for i in group}, schedule,",
     "run_together(spec, dict.fromkeys(group), schedule,",
     "a group under a checkpoint without its realizations' states"),
    (R, "                    failed = failed or exc", "                    raise",
     "a group's failure raised before the others have ended"),
    # -- the scenes' analysis: the walls' RMS forces, the transmission, the energy kept -----
    (ASC, "rms = np.sqrt(np.mean(F * F, axis=1))", "rms = np.sqrt(np.mean(F * F, axis=1) / 2)",
     "transmission: a wall's RMS force over sqrt(2)"),
    (ASC, 'attrs["force_rms_right_mean"] / attrs["force_rms_left_mean"]',
     'attrs["force_rms_left_mean"] / attrs["force_rms_right_mean"]',
     "transmission: left over right"),
    (ASC, "H0 = H[:, :1] + D[:, :1]", "H0 = H[:, :1]",
     "energy kept: H(0) without what the dashpots took by the first sample"),
    (ASC, ' or "work_in" in ds:', ":", "energy kept: of a driven chain too (H(0) = 0)"),
]


def apply(src: str, old: str, new: str) -> str:
    n = src.count(old)
    if n != 1:
        raise ValueError(f"old text occurs {n} times (must be once): {old!r}")
    return src.replace(old, new)


def check_texts() -> list[str]:
    """Mutations whose old text does not occur exactly once in the sources."""
    bad = []
    for f, old, new, desc in MUTATIONS:
        try:
            apply((ROOT / f).read_text(), old, new)
        except ValueError as e:
            bad.append(f"{desc}: {f}: {e}")
    return bad


def copy_tree(dst: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc", ".pytest_cache")
    shutil.copytree(ROOT / "granular_cli", dst / "granular_cli", ignore=ignore)
    shutil.copytree(ROOT / "tests", dst / "tests", ignore=ignore)
    shutil.copytree(ROOT / "scripts", dst / "scripts", ignore=ignore)  # tests run some of them
    shutil.copy2(ROOT / "pyproject.toml", dst / "pyproject.toml")


def run_tests(folder: Path, tests, timeout: float, cache: Path,
              collect_only: bool = False) -> tuple[int | None, str]:
    env = dict(os.environ, GRANCHAIN_CACHE_DIR=str(cache), PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("PYTHONPATH", None)
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
           *(["--collect-only"] if collect_only else []), *tests]
    try:
        r = subprocess.run(cmd, cwd=folder, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "timeout"
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.strip()]
    return r.returncode, lines[-1] if lines else ""


def imported_from(folder: Path, cache: Path) -> str:
    env = dict(os.environ, GRANCHAIN_CACHE_DIR=str(cache))
    env.pop("PYTHONPATH", None)
    return subprocess.run([sys.executable, "-c", "import granular_cli; print(granular_cli.__file__)"],
                          cwd=folder, env=env, capture_output=True, text=True,
                          check=True).stdout.strip()


def one(i: int, mutation, tests, timeout: float, base: Path) -> dict:
    f, old, new, desc = mutation
    folder = base / f"m{i:02d}"
    copy_tree(folder)
    p = folder / f
    p.write_text(apply(p.read_text(), old, new))
    cache = base / f"cache{i:02d}"  # fresh: nothing compiled for another mutation
    cache.mkdir()
    t0 = time.time()
    rc, last = run_tests(folder, tests, timeout, cache)
    dt = time.time() - t0
    status = "SURVIVED" if rc == 0 else "KILLED"
    how = "timeout" if rc is None else ("tests pass" if rc == 0 else last)
    shutil.rmtree(folder, ignore_errors=True)
    shutil.rmtree(cache, ignore_errors=True)
    return dict(i=i, file=f, desc=desc, status=status, seconds=dt, how=how)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-k", default=None, help="only mutations whose description contains this")
    ap.add_argument("-j", "--jobs", type=int, default=1, help="mutations run in parallel")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per mutation")
    ap.add_argument("--tests", nargs="+", default=None,
                    help="the tests of every mutation (default: tests_for its file)")
    ap.add_argument("--from", dest="first", type=int, default=1,
                    help="only mutations numbered from this one on (--list shows the numbers)")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the run of the unmutated copy (which must pass); its tests "
                         "are still collected")
    args = ap.parse_args(argv)

    bad = check_texts()
    if bad:
        print("mutations whose old text is not found exactly once:", *bad, sep="\n  ")
        return 2
    todo = [(i, m) for i, m in enumerate(MUTATIONS, 1)
            if (args.k is None or args.k in m[3]) and i >= args.first]
    if args.list:
        for i, (f, _, _, desc) in todo:
            print(f"{i:3d}  {f:28s} {desc}")
        return 0

    started = datetime.datetime.now().astimezone()
    print(f"granchain mutation check, {started:%Y-%m-%d %H:%M %Z}, {platform.node()} "
          f"({platform.machine()}, {os.cpu_count()} cores), Python {platform.python_version()}")
    print("command: " + shlex.join(["python", "scripts/mutation_check.py",
                                    *(sys.argv[1:] if argv is None else argv)]))
    print("tests: " + (" ".join(args.tests) if args.tests else
                       f"{' '.join(DEFAULT_TESTS)}; for analysis/: {' '.join(ANALYSIS_TESTS)}"))
    print(f"{len(todo)} mutations, fresh GRANCHAIN_CACHE_DIR each, timeout {args.timeout:g} s",
          flush=True)
    with tempfile.TemporaryDirectory(prefix="granchain-mutants-") as tmp:
        base = Path(tmp)
        copy_tree(base / "baseline")
        (base / "cache00").mkdir()
        where = imported_from(base / "baseline", base / "cache00")
        if not where.startswith(str(base / "baseline")):
            print(f"the copy imports granular_cli from {where}, not from the copy")
            return 2
        every = sorted(set(tests_for("", args.tests)) | set(tests_for("granular_cli/analysis/",
                                                                      args.tests)))
        # without the baseline's run its tests are still collected (seconds): a package the
        # tests import that is not installed, or a test named here that does not exist, would
        # otherwise fail every mutant's tests and be counted as a kill
        rc, last = run_tests(base / "baseline", every, args.timeout, base / "cache00",
                             collect_only=args.no_baseline)
        what = "collected" if args.no_baseline else "pass"
        print(f"baseline (no mutation): {what if rc == 0 else 'FAIL'}: {last}", flush=True)
        if rc != 0:
            return 2
        shutil.rmtree(base / "baseline")
        rows = []
        print(f"{'#':>3}  {'result':8s} {'s':>5}  {'file':28s} mutation  (how)")
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futs = [pool.submit(one, i, m, tests_for(m[0], args.tests), args.timeout, base)
                    for i, m in todo]
            for fut in futs:
                r = fut.result()
                rows.append(r)
                print(f"{r['i']:3d}  {r['status']:8s} {r['seconds']:5.0f}  {r['file']:28s} "
                      f"{r['desc']}  ({r['how']})", flush=True)
    survived = [r for r in rows if r["status"] == "SURVIVED"]
    minutes = (datetime.datetime.now().astimezone() - started).total_seconds() / 60
    print(f"summary: {len(rows) - len(survived)} killed, {len(survived)} survived of {len(rows)}"
          f" ({minutes:.0f} min)")
    for r in survived:
        print(f"  SURVIVED: {r['file']}: {r['desc']}")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
