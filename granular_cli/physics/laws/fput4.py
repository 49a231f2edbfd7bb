"""The Hertz force expanded about the precompression to x^3 (docs/MODEL.md §7):
c = K2 x + K3 x^2 + K4 x^3 with K4 = -K' / (24 delta'^2) < 0 (chain.fput_coefficients), its
static part cancelled; V = K2 x^2/2 + K3 x^3/3 + K4 x^4/4, unbounded below: past its barrier a
contact runs away (docs/STABILITY.md)."""

from __future__ import annotations

from .base import AdviceRow, Form, Law
from .fput3 import NEEDS_PRECOMPRESSION

CODE = 4


def force(x, A, invdelta, K, K3, K4):
    return x * (K + x * (K3 + K4 * x))


def force_stiffness(x, A, invdelta, K, K3, K4):
    return x * (K + x * (K3 + K4 * x)), K + x * (2.0 * K3 + 3.0 * K4 * x)


def energy(x, A, delta, invdelta, K, K3, K4):
    return x * x * (0.5 * K + x * (K3 / 3.0 + 0.25 * K4 * x))


LAW = Law(
    name="fput4", label="fput4",
    summary="the Hertz force expanded about the precompression to x^3: K2 x + K3 x^2 + K4 x^3",
    form=Form(CODE, force, force_stiffness, energy),
    needs_precompression_why=NEEDS_PRECOMPRESSION,
    runaway=1.2,
    advice=AdviceRow(rank=2, speedup=1.92),
)
