"""The linearized chain (docs/MODEL.md §1, Eq. 5): c = K'_n x, the Hertz chain with F > 0
expanded to first order about rest (K'_n its stiffness), V = K'_n x^2 / 2; contacts never open."""

from __future__ import annotations

from .base import AdviceRow, Form, Law

CODE = 2


def force(x, A, invdelta, K, K3, K4):
    return K * x


def force_stiffness(x, A, invdelta, K, K3, K4):
    return K * x, K


def energy(x, A, delta, invdelta, K, K3, K4):
    return 0.5 * K * x * x


LAW = Law(
    name="harmonic", label="harmonic",
    summary="the linearized chain K (u_{n-1} - u_n) (Eq. 5)",
    form=Form(CODE, force, force_stiffness, energy),
    needs_precompression_why="without precompression there is no linear coupling",
    linear=True,
    advice=AdviceRow(rank=0, speedup=3.53),
)
