"""An independent nonlinear reference (docs/MODEL.md §1, §3, §6): scipy's DOP853 at
rtol = 1e-12 on Eq. 1 in normalized units, with a right-hand side and observables written here
in plain numpy from the textbook formulas (not granchain's kernels), against granchain's
fourth-order integrators on a 40-bead disordered chain; and Nesterenko's solitary wave of the
sonic vacuum, whose speed goes as v_max^(1/5).

Tolerances (measured errors are 1e-11 .. 2e-8): u and p, absolute 1e-7 (amplitudes are O(1));
m2 and P, relative 1e-7; the centre energy and the profiles h_n (fractions of E), absolute
1e-7; the velocities, absolute 1e-7; the gap indicators, equal wherever the reference's
overlap delta'_n + x_n is farther than 1e-6 from 0.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granular_cli import spec_from_dict
from granular_cli.chain import HERTZ_F0, build_chain
from granular_cli.initial import initial_state, make_chain
from granular_cli.realization import run_realization
from granular_cli.stepper import Stepper
from granular_cli.observe import make_schedule
from granular_cli.observe.gaps import gap_contacts

from conftest import paper_chain, small_spec

N = 40
T_MAX = 30.0
TOL = 1e-7


class Reference:
    """Eq. 1 with y = (u_1..u_N, v_1..v_N): m_n v_n' = F_n - F_{n+1},
    F_n = A_n [delta_n + u_{n-1} - u_n]_+^(3/2) (static part included; walls u = 0)."""

    def __init__(self, radii, alpha, precompression):
        self.A, self.d, self.m = paper_chain(radii, alpha, precompression)

    def x(self, u):
        U = np.concatenate([[0.0], u, [0.0]])
        return U[:-1] - U[1:]

    def rhs(self, t, y):
        n = self.m.size
        F = self.A * np.maximum(self.d + self.x(y[:n]), 0.0) ** 1.5
        return np.concatenate([y[n:], (F[:-1] - F[1:]) / self.m])

    def solve(self, u0, v0, times):
        s = solve_ivp(self.rhs, (0.0, times[-1]), np.concatenate([u0, v0]), method="DOP853",
                      rtol=1e-12, atol=1e-14, t_eval=times)
        assert s.success
        n = self.m.size
        return s.y[:n].T, s.y[n:].T  # u(t_j), v(t_j)

    def V(self, u):
        """Eq. 4 of every contact 1..N+1."""
        x, A, d = self.x(u), self.A, self.d
        return 0.4 * A * np.maximum(d + x, 0.0) ** 2.5 - 0.4 * A * d ** 2.5 - A * d ** 1.5 * x

    def E(self, u, v):
        """Eq. 3, beads 1..N: m v^2 / 2 + (V_n + V_{n+1}) / 2."""
        V = self.V(u)
        return 0.5 * self.m * v * v + 0.5 * (V[:-1] + V[1:])

    def H(self, u, v):
        return float(np.sum(0.5 * self.m * v * v) + np.sum(self.V(u)))


CASES = [  # precompression, kind, amplitude, site (N//2 = 20), method, dt
    (True, "momentum", 1.0, 13, "SABA2C", 0.005),
    (True, "displacement", 1.5, 27, "ABA864", 0.005),  # contact 27 starts open
    (False, "momentum", 1.0, 15, "SABA2C", 0.005),
    (False, "displacement", 1.0, 24, "ABA864", 0.005),
]


def _spec(prec, kind, amp, site, method, dt):
    return spec_from_dict(small_spec(**{
        "chain.N": N, "chain.alpha": 2.0, "chain.precompression": prec,
        "excitation.kind": kind, "excitation.amplitude": amp, "excitation.site": site,
        "ensemble.seed": 3, "ensemble.realizations": 1,
        "integration.method": method, "integration.dt": dt, "integration.t_max": T_MAX,
        "output.points_per_decade": 10,
        "observe": {"profiles": {"times": [2.0, 11.0, T_MAX]},
                    "gaps": {"half_width": 12, "interval": 1.5},
                    "velocities": {"times": [4.0, 17.5, T_MAX], "realizations": [0]}}}))


@pytest.mark.parametrize("prec,kind,amp,site,method,dt", CASES)
def test_granchain_agrees_with_dop853(prec, kind, amp, site, method, dt):
    spec = _spec(prec, kind, amp, site, method, dt)
    sched = make_schedule(spec)
    res = run_realization(spec, 0)
    ref = Reference(res["radii"], 2.0, prec)  # the radii are the input
    n0 = site
    u0, v0 = np.zeros(N), np.zeros(N)
    if kind == "displacement":
        u0[n0 - 1] = amp
    else:
        v0[n0 - 1] = amp
    steps = np.unique(np.concatenate([sched.samples, sched.profiles, sched.gaps,
                                      sched.velocities]))
    U, Vel = ref.solve(u0, v0, steps * dt)
    at = {int(s): j for j, s in enumerate(steps)}

    # the trajectory, stepped by granchain's integrator to each observation time
    chain = make_chain(spec, 0)
    u, p = initial_state(spec, chain)
    stepper = Stepper(chain, method, dt, window=True, start=n0)
    done = 0
    for s in steps:
        stepper.advance(u, p, int(s) - done)
        done = int(s)
        j = at[done]
        assert np.abs(u[1:-1] - U[j]).max() < TOL
        assert np.abs(p[1:-1] - ref.m * Vel[j]).max() < TOL
    assert u[0] == u[-1] == 0.0

    # the log-spaced observables
    H0 = ref.H(u0, v0)
    for k, s in enumerate(sched.samples):
        E = ref.E(U[at[s]], Vel[at[s]])
        h = E / E.sum()
        n = np.arange(1, N + 1)
        m2 = np.sum((n - n0) ** 2 * h)
        P = 1.0 / np.sum(h * h)
        assert res["m2"][k] == pytest.approx(m2, rel=TOL)
        assert res["participation"][k] == pytest.approx(P, rel=TOL)
        assert abs(res["center_energy"][k] - h[n0 - 1]) < TOL
        assert res["energy"][k] == pytest.approx(H0, rel=TOL)
        assert res["energy_error"][k] < TOL
    assert res["m2"][-1] > 10.0  # the energy has spread: m2 tells n0 from its neighbours

    # energy profiles and velocity snapshots
    for k, s in enumerate(sched.profiles):
        E = ref.E(U[at[s]], Vel[at[s]])
        prof = res["energy_profile"][k]
        assert prof[0] == prof[-1] == 0.0
        assert np.abs(prof[1:-1] - E / E.sum()).max() < TOL
    for k, s in enumerate(sched.velocities):
        vel = res["velocity"][k]
        assert vel[0] == vel[-1] == 0.0
        assert np.abs(vel[1:-1] - Vel[at[s]]).max() < TOL

    # gaps: contact c open when delta'_c + u_{c-1} - u_c < 0
    contacts = gap_contacts(spec)
    opened = 0
    for k, s in enumerate(sched.gaps):
        overlap = (ref.d + ref.x(U[at[s]]))[contacts - 1]
        sure = np.abs(overlap) > 1e-6
        np.testing.assert_array_equal(res["gap_open"][k][sure], (overlap < 0)[sure])
        opened += int(np.sum(overlap[sure] < 0))
    assert opened >= 3  # gaps do open (F = 0: also the far, untouched contacts stay closed)
    if not prec:
        far = np.abs(contacts - n0) > 10
        assert not res["gap_open"][0][far].any()


def _peak_passages(amp, beads, dt=0.05):
    """Times (interpolated, parabola through the largest sample) and heights of the
    velocity peak of the leading pulse at each bead, in a homogeneous F = 0 chain of 400 beads
    kicked at bead 1 (next to the wall), stepped with granchain's Stepper."""
    n = 400
    chain = build_chain(np.ones(n + 2), 1.0, HERTZ_F0)
    u, p = np.zeros(n + 2), np.zeros(n + 2)
    p[1] = amp  # m' = 1
    stepper = Stepper(chain, "SABA2C", dt, window=True, start=1)
    rec = [[] for _ in beads]
    last = beads[-1]
    for _ in range(int(2000.0 / dt)):  # the slower pulse (amp 0.5) passes bead 310 at t ~ 870
        stepper.advance(u, p, 1)
        for r, b in zip(rec, beads):
            r.append(p[b])
        if p[last + 10] != 0.0 and p[last] < 0.25 * max(rec[-1]):
            break
    else:
        pytest.fail(f"no pulse passed bead {last} by t = 2000")
    snapshot = p[1:-1].copy()
    out = []
    for r in rec:
        v = np.array(r)
        k = int(np.argmax(v))
        y0, y1, y2 = v[k - 1], v[k], v[k + 1]
        off = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
        out.append(((k + 1 + off) * dt, y1 - 0.25 * (y0 - y2) * off))
    return out, snapshot


def test_nesterenko_solitary_wave_speed_goes_as_amplitude_to_one_fifth():
    beads = (100, 200, 300)
    speeds, heights = [], []
    for amp in (0.5, 16.0):
        passages, snap = _peak_passages(amp, beads)
        t = [x[0] for x in passages]
        vmax = [x[1] for x in passages]
        # a solitary wave: constant speed and height over 200 beads, about 5 beads wide
        v1, v2 = 100.0 / (t[1] - t[0]), 100.0 / (t[2] - t[1])
        assert v1 == pytest.approx(v2, rel=1e-3)
        assert vmax[0] == pytest.approx(vmax[2], rel=1e-3)
        front = int(np.argmax(snap))  # the leading pulse is the tallest
        assert front > beads[-1] - 1 and snap[front + 12:].max() < 1e-3 * snap[front]
        width = np.sum(snap[front - 10:front + 11] > 0.05 * snap[front])
        assert 3 <= width <= 7
        speeds.append((v1 + v2) / 2)
        heights.append(np.mean(vmax))
    # theory: V ~ v_max^(1/5) (and the leading pulse carries a fixed share of the kick)
    exponent = np.log(speeds[1] / speeds[0]) / np.log(heights[1] / heights[0])
    assert exponent == pytest.approx(0.2, rel=0.02)
    assert speeds[1] / speeds[0] == pytest.approx(32.0 ** 0.2, rel=0.02)
    assert heights[1] / heights[0] == pytest.approx(32.0, rel=0.02)

