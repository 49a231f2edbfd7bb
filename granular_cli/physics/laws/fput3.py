"""The Hertz force expanded about the precompression to x^2 (docs/MODEL.md §7):
c = K2 x + K3 x^2 with K2 = K', K3 = K' / (4 delta') (chain.fput_coefficients), its static
part cancelled; V = K2 x^2/2 + K3 x^3/3.  A contact never opens; V turns down for x < 0 past
the barrier at x = -K2 / K3 (the runaway, docs/STABILITY.md)."""

from __future__ import annotations

from .base import AdviceRow, Form, Law

CODE = 3

#: why an expansion about the precompression needs one
NEEDS_PRECOMPRESSION = ("it expands the Hertz force about the precompression; there is no "
                        "expansion about F = 0")


def force(x, A, invdelta, K, K3, K4):
    return x * (K + K3 * x)


def force_stiffness(x, A, invdelta, K, K3, K4):
    return x * (K + K3 * x), K + 2.0 * K3 * x


def energy(x, A, delta, invdelta, K, K3, K4):
    return x * x * (0.5 * K + x * K3 / 3.0)


LAW = Law(
    name="fput3", label="fput3",
    summary="the Hertz force expanded about the precompression to x^2: K2 x + K3 x^2",
    form=Form(CODE, force, force_stiffness, energy),
    needs_precompression_why=NEEDS_PRECOMPRESSION,
    runaway=1.7,
    advice=AdviceRow(rank=1, speedup=2.07),
)
