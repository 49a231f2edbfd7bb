"""An independent reference for the driven wall and the dashpots (docs/MODEL.md §9): scipy's
DOP853 at rtol = 1e-12 on the equations of motion written here in plain numpy from the
textbook formulas (not granchain's kernels or its splitting), against granchain's stage loop
with its drive and its dashpot substeps, on a 16-bead disordered Hertz chain with
precompression.

The equations, in normalized units, beads n = 1..N, contact c between beads c-1 and c
(c = 1..N+1), overlap o_c = delta'_c + u_{c-1} - u_c:

    m_n dv_n/dt = (F_n + D_n) - (F_{n+1} + D_{n+1}),   F_c = A'_c [o_c]_+^(3/2),
    D_c = g w_c (v_{c-1} - v_c),  w_c = 1 (dashpot) or sqrt(o_c) (Kuwabara-Kono) where o_c > 0,
                                  0 where the contact is open,
    u_0(t) = a r(t) sin(w t), r = sin^2(pi t / 2T) on [0, T], 1 after (v_0 = du_0/dt),
    u_{N+1} = v_{N+1} = 0,

and the energy the dashpots take, dW_diss/dt = g sum_c w_c (v_{c-1} - v_c)^2 (the wall
contacts included).  The chain's arrays come from its radii by the paper's formulas
(R~ = (alpha + 1) R / 2, r = R / R~, a = sqrt(2 r r' / (r + r')), A' = a / 6,
delta' = a^(-2/3), m' = r^3).  granchain's scheme is of second order overall (Strang's
splitting around the dashpots' Crank-Nicolson substep): its error against the reference must
fall by 4 as dt halves.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granular_cli import spec_from_dict
from granular_cli.initial import make_chain
from granular_cli.stepper import Stepper

from conftest import paper_chain, small_spec

N, T_END = 16, 40.0
DRIVE = (0.3, 0.8, 10.0)  # a (delta~), w (omega_c), ramp T
GAMMA = 0.05


def _wall(t):
    a, w, T = DRIVE
    if t < T:
        x = math.pi * t / (2 * T)
        r, dr = math.sin(x) ** 2, math.pi / (2 * T) * 2 * math.sin(x) * math.cos(x)
    else:
        r, dr = 1.0, 0.0
    return a * r * math.sin(w * t), a * (dr * math.sin(w * t) + r * w * math.cos(w * t))


class Reference:
    def __init__(self, radii, alpha, root):
        self.A, self.d, self.m = paper_chain(radii, alpha, True)
        self.root = root

    def rhs(self, t, y):
        u0, v0 = _wall(t)
        U = np.concatenate([[u0], y[:N], [0.0]])
        V = np.concatenate([[v0], y[N:2 * N], [0.0]])
        o = self.d + U[:-1] - U[1:]
        closed = o > 0
        w = np.where(closed, np.sqrt(np.where(closed, o, 0.0)) if self.root else 1.0, 0.0)
        dv = V[:-1] - V[1:]
        force = self.A * np.maximum(o, 0.0) ** 1.5 + GAMMA * w * dv
        return np.concatenate([y[N:2 * N], (force[:-1] - force[1:]) / self.m,
                               [GAMMA * np.sum(w * dv * dv)]])

    def solve(self):
        s = solve_ivp(self.rhs, (0.0, T_END), np.zeros(2 * N + 1), method="DOP853",
                      rtol=1e-12, atol=1e-14)
        assert s.success
        y = s.y[:, -1]
        return y[:N], y[N:2 * N], y[-1]


def _granchain(chain, dt, root):
    st = Stepper(chain, "SABA2", dt, window=False)
    st.drive(*DRIVE)
    st.damp(GAMMA, True, root)
    u, p = np.zeros(N + 2), np.zeros(N + 2)
    st.advance(u, p, int(round(T_END / dt)), 0)
    return u[1:-1], p[1:-1] * chain.invm[1:-1], float(st.work[1])


@pytest.mark.parametrize("root", [False, True], ids=["dashpot", "kuwabara_kono"])
def test_a_driven_damped_chain_against_dop853_at_the_second_order(root):
    spec = spec_from_dict(small_spec(**{"chain.N": N, "chain.precompression": True}))
    chain = make_chain(spec, 0)
    u_ref, v_ref, diss_ref = Reference(chain.radii, spec.chain.alpha, root).solve()
    assert np.max(np.abs(u_ref)) > 0.05 and diss_ref > 1e-4  # the drive and the loss are felt
    errors = []
    for dt in (0.02, 0.01):
        u, v, diss = _granchain(chain, dt, root)
        err = max(np.max(np.abs(u - u_ref)), np.max(np.abs(v - v_ref)))
        errors.append((err, abs(diss - diss_ref) / diss_ref))
    (e1, d1), (e2, d2) = errors
    assert e2 < 1e-6 and d2 < 3e-6  # measured 1.4e-7 / 3.9e-7 (u / v) and 8e-7 (W_diss)
    assert 3.0 < e1 / e2 < 5.0  # second order: 4 as dt halves
    assert 3.0 < d1 / d2 < 5.0
