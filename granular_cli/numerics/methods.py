"""The splitting methods as data (docs/MODEL.md §4): each a palindromic table of stages, a
(kind, coefficient) pair each — DRIFT u += c tau p / m, KICK p += c tau f(u), CORRECTOR
p -= c tau^3 H(u) M^-1 f(u) — with its order and reference; the methods with a tangent map
follow from the kinds.  No numba: the spec reads it; integrators.py's stage loop runs it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..interface.names import METHOD_NAMES

#: stage kinds (compile-time constants in the kernels)
DRIFT, KICK, CORRECTOR = 0, 1, 2


class Stages(NamedTuple):
    """A method's stage table as the kernels take it: kinds (int64) and coefficients."""

    kinds: np.ndarray
    coefs: np.ndarray


@dataclass(frozen=True)
class Method:
    name: str
    order: int  # order of the energy error while the force is smooth
    kinds: tuple
    coefs: tuple
    reference: str

    @property
    def stages(self) -> Stages:
        """The stage table as the kernels take it (integrate)."""
        return Stages(np.array(self.kinds, dtype=np.int64), np.array(self.coefs, dtype=np.float64))

    def __post_init__(self):
        if self.kinds != tuple(reversed(self.kinds)) or len(self.kinds) < 3:
            raise ValueError(f"method {self.name}: the stage table must be palindromic")
        for kind, what in ((DRIFT, "drift"), (KICK, "kick")):  # consistent: one step is dt
            total = sum(c for k, c in zip(self.kinds, self.coefs) if k == kind)
            if abs(total - 1.0) > 1e-12:
                raise ValueError(f"method {self.name}: its {what} coefficients sum to "
                                 f"{total:.15g}, not 1")

    def force_evaluations_per_step(self) -> int:
        """Force evaluations per step with merged end stages (a corrector counts as one)."""
        n = sum(1 for k in self.kinds if k in (KICK, CORRECTOR))
        if self.kinds[0] == self.kinds[-1] and self.kinds[0] != DRIFT:
            n -= 1
        return n

    def reach_per_step(self) -> int:
        """Sites a disturbance can advance per step: 1 per kick, 2 per corrector (unmerged)."""
        return sum(1 if k == KICK else 2 if k == CORRECTOR else 0 for k in self.kinds)


_C1 = 0.5 - math.sqrt(3.0) / 6.0
_C2 = math.sqrt(3.0) / 3.0
_G = (2.0 - math.sqrt(3.0)) / 24.0

# ABA864 (Blanes, Casas, Farres, Laskar, Makazaga, Murua 2013): a1 b1 a2 b2 a3 b3 a4 b4 a4 b3 ...
_A864 = (0.0711334264982231177779, 0.241153427956640098736, 0.521411761772814789212,
         -0.333698616227678005727)
_B864 = (0.183083687472197221962, 0.310782859898574869508, -0.0265646185119588006972,
         0.0653961422823734184560)
# Yoshida / Forest-Ruth 4th order: drifts w1/2, (w0+w1)/2, (w0+w1)/2, w1/2; kicks w1, w0, w1
_W1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
_W0 = -(2.0 ** (1.0 / 3.0)) / (2.0 - 2.0 ** (1.0 / 3.0))


def _palindrome(drifts, kicks):
    """Stage table D d1 K k1 D d2 ... K kn D dn+1, mirrored: d's and k's of the first half."""
    kinds, coefs = [], []
    full_d = list(drifts) + list(reversed(drifts))
    full_k = list(kicks) + list(reversed(kicks[:-1]))
    for i, kc in enumerate(full_k):
        kinds += [DRIFT, KICK]
        coefs += [full_d[i], kc]
    kinds.append(DRIFT)
    coefs.append(full_d[-1])
    return tuple(kinds), tuple(coefs)


_TABLE = {
    "ABA2": Method("ABA2", 2, (DRIFT, KICK, DRIFT), (0.5, 1.0, 0.5), "leapfrog / Stormer-Verlet"),
    "SABA2": Method("SABA2", 2, (DRIFT, KICK, DRIFT, KICK, DRIFT),
                    (_C1, 0.5, _C2, 0.5, _C1), "Laskar & Robutel 2001"),
    "SABA2C": Method("SABA2C", 4, (CORRECTOR, DRIFT, KICK, DRIFT, KICK, DRIFT, CORRECTOR),
                     (_G, _C1, 0.5, _C2, 0.5, _C1, _G), "Laskar & Robutel 2001, with corrector"),
    "ABA864": Method("ABA864", 4, *_palindrome(_A864, _B864),
                     "Blanes, Casas, Farres, Laskar, Makazaga & Murua 2013"),
    "YOSHIDA4": Method("YOSHIDA4", 4, *_palindrome((_W1 / 2, (_W0 + _W1) / 2), (_W1, _W0)),
                       "Yoshida 1990 / Forest & Ruth 1990"),
}
METHODS = {name: _TABLE[name] for name in METHOD_NAMES}  # the names: names.py, defined once
#: the methods with a tangent map (observe.lyapunov): those without a corrector, whose every
#: stage has its tangent (integrators._stage); it follows from the stage kinds
TANGENT_METHODS = tuple(n for n, m in METHODS.items() if CORRECTOR not in m.kinds)


def get_method(name: str) -> Method:
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"unknown method '{name}' (allowed: {', '.join(METHODS)})") from None
