"""What a contact law declares (one module of this package per law).

A law's kernels are plain Python functions of one contact, compiled by numba into the shared
loops of forces.py (``njit(inline="always")``): no numba here, so that the spec, the advice and
``granchain status`` can ask a law without loading the kernels.  Their arguments are the
contact's compression relative to rest x = u_{n-1} - u_n and its coefficients:

- ``force(x, A, invdelta, K, K3, K4)``: the contact force c(x), less its static part (c(0) = 0);
- ``force_stiffness(x, A, invdelta, K, K3, K4)``: (c(x), dc/dx), the corrector's, the tangent
  map's and the stability limit's stiffness;
- ``energy(x, A, delta, invdelta, K, K3, K4)``: the contact's potential V(x), V(0) = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional


@dataclass(frozen=True)
class AdviceRow:
    """A law's place in the model advice (advice.py, docs/MODELS.md): its rank by cost at the
    paper's scale (0 the cheapest) and Hertz's wall time over its own at the paper-scale point
    (u = 0.1, N = 2e4, t_max = 1e4)."""

    rank: int
    speedup: float


@dataclass(frozen=True)
class Form:
    """A law as the kernels run it: its model code (compiled into the loops of forces.py) and
    its three per-contact kernels."""

    code: int
    force: Callable
    force_stiffness: Callable
    energy: Callable
    #: the contact arrays carry the static overlap delta'_n (and 1/delta'_n); False: they are 0
    overlap: bool = True
    #: the chain linearized at rest has a spectrum (F > 0): normal modes, a sound speed, a dt limit
    linear_spectrum: bool = True


@dataclass(frozen=True)
class Law:
    """A contact law: the spec's ``model``.  ``form`` runs it with precompression (F > 0),
    ``sonic`` without (F = 0, the sonic vacuum; None: the law needs precompression, and
    ``needs_precompression_why`` says why)."""

    name: str
    label: str  # as a run's label writes it
    summary: str  # one line: what the law is
    form: Form
    sonic: Optional[Form] = None
    needs_precompression_why: str = ""
    #: the force is linear in the displacements: the normalized observables do not depend on
    #: the amplitude
    linear: bool = False
    #: the energy H is conserved by the flow (the energy error is the integrator's alone)
    conservative: bool = True
    #: a contact opens (no force) where the beads part, delta_n + u_{n-1} - u_n <= 0 (Hertz's);
    #: False: it never does (an expansion, the harmonic chain), and a dashpot always acts there
    contacts_open: bool = False
    #: the amplitude (u or du/dt) from which its realizations may run away past the potential's
    #: barrier (docs/STABILITY.md); None: no barrier
    runaway: Optional[float] = None
    advice: Optional[AdviceRow] = None

    @property
    def needs_precompression(self) -> bool:
        return self.sonic is None

    def form_for(self, precompression: bool) -> Form:
        """The form that runs this law with (True) or without (False) precompression;
        ValueError (one line, naming the key) where the law needs it."""
        if precompression:
            return self.form
        if self.sonic is None:
            raise ValueError(f"model: '{self.name}' needs chain.precompression: true "
                             f"({self.needs_precompression_why})")
        return self.sonic

    def code(self, precompression: bool) -> int:
        """The model code the kernels run this law with."""
        return self.form_for(precompression).code

    def has_linear_spectrum(self, precompression: bool) -> bool:
        """Whether the chain linearized at rest has a spectrum (normal modes, a long-wave sound
        speed): not without precompression, the sonic vacuum."""
        return self.form_for(precompression).linear_spectrum
