"""Which contact model a scene requires: the decision table of docs/MODELS.md, in one place.

For a chain of α = 2 with precompression (F > 0) excited by a displacement u or a momentum u̇
of one bead, the cheapest of the four models (harmonic, fput3, fput4, hertz: the order of
their cost) that agrees with Hertz at each of two tolerances: |Δβ(t_max)| ≤ 0.01 and
|Δ⟨P⟩*|/⟨P⟩* ≤ 2%, or 0.05 and 10% (both 95% paired bootstrap bands inside them;
docs/MODELS.md, "How it is measured").

One table for each kind of excitation (columns of DECISION): after a kick the harmonic chain
serves further than after a displacement (β = 1.5 is the same in every model there; ⟨P⟩*
decides), and fput4 further up.

Where the numbers come from: the twenty points of the stated scale (docs/models/points/:
N = 2·10⁴, t_max = 10⁴, 100 realizations, the four models paired on the same chains, u = 0.01
… 10, three per decade, after a displacement and after a kick); a boundary lies between the
two grid amplitudes it separates, near their geometric middle (DECISION's comments name the
measurement that placed it).  The speed-ups are those of the
paper-scale point (`configs/models/speed.yaml`: N = 2·10⁴, t_max = 10⁴, 16 realizations,
u = 0.1): the wall time of Hertz's run over the model's.

``DECISION`` and ``SPEEDUP`` are the two tables of docs/MODELS.md ("Decision table" and the
cost at the paper's scale); tests/test_advice.py reads both there and compares.  Each law
declares its own row (physics/laws/: its rank by cost, its speed-up, its runaway amplitude):
CHEAPEST_FIRST, SPEEDUP and RUNAWAY are read from the laws, and a law without a row gets no
advice (``no_advice_reason``).  No numpy: the CLI's ``status`` prints the advice without
loading the kernels.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from ..physics.laws import LAWS

#: the two tolerances: (|beta_model - beta_hertz| at t_max, |<P>*_model / <P>*_hertz - 1|)
TOLERANCES = ((0.01, 0.02), (0.05, 0.10))
#: the models of the table, cheapest first (their cost at the paper's scale: each law's rank)
CHEAPEST_FIRST = tuple(sorted((n for n, law in LAWS.items() if law.advice is not None),
                              key=lambda n: LAWS[n].advice.rank))
#: the kinds of excitation the table has columns for, in its order
KINDS = ("displacement", "momentum")
#: (lowest amplitude of the row, inclusive; after a displacement the model at TOLERANCES[0],
#: at TOLERANCES[1]; after a kick the same two), in increasing amplitude; a row holds up to the
#: next row's amplitude, exclusive
DECISION = (
    (0.0, "harmonic", "harmonic", "harmonic", "harmonic"),
    (0.02, "fput3", "harmonic", "harmonic", "harmonic"),
    (0.03, "fput3", "fput3", "harmonic", "harmonic"),  # displacement: harmonic Δβ -0.052, 0.0464
    (0.07, "fput3", "fput3", "fput3", "harmonic"),  # kick: harmonic <P>* -4.3% at 0.1
    (0.15, "fput4", "fput3", "fput4", "fput3"),  # fput3's bands cross 0.01 / 2% at 0.215
    (0.3, "hertz", "fput3", "fput4", "fput3"),  # displacement: fput4's Δβ band to 0.011 at 0.464
    (0.7, "hertz", "hertz", "hertz", "hertz"),  # gaps: at 1 fput4's <P>* -6.1%, -6.9% (kick)
)
#: Hertz's wall time over the model's, the paper-scale point (u = 0.1, N = 2e4, t_max = 1e4)
SPEEDUP = {n: LAWS[n].advice.speedup for n in CHEAPEST_FIRST}
#: the law the others are measured against: the dearest, Hertz's (speed-up 1)
REFERENCE = CHEAPEST_FIRST[-1]
#: the amplitude (u or u̇) from which an FPUT chain's realizations may run away past its
#: potential's barrier: the smallest threshold bisected over five realizations, rounded down
#: (docs/STABILITY.md, "The runaway of the FPUT chains")
RUNAWAY = {n: law.runaway for n, law in LAWS.items() if law.runaway is not None}
#: where the measurements and the table are described
DOC = "docs/MODELS.md"
#: the scene the table was measured for
MEASURED = "α = 2, F > 0, a displacement or momentum excitation of one bead, u > 0"


@dataclass(frozen=True)
class Advice:
    """The cheapest model that agrees with Hertz at each tolerance (``models``, in the order
    of TOLERANCES) for the scene of a spec, and that spec's own model."""

    kind: str
    amplitude: float
    models: tuple
    model: str

    def departs(self) -> list:
        """The tolerances (indices into TOLERANCES) at which the spec's model is cheaper than
        the cheapest that agrees: it departs from Hertz there."""
        rank = CHEAPEST_FIRST.index
        return [i for i, m in enumerate(self.models) if rank(self.model) < rank(m)]

    def line(self) -> str:
        """One line: the scene and the model for each tolerance, with its speed-up."""
        sym = "u" if self.kind == "displacement" else "u̇"
        (b0, p0), (b1, p1) = TOLERANCES
        m0, m1 = self.models
        scene = f"model: at {sym} = {self.amplitude:g} ({self.kind}, α = 2, F > 0)"
        if m0 == m1 == REFERENCE:
            return (f"{scene} no cheaper model agrees with Hertz within {b0:g} in β / "
                    f"{p0:.0%} in ⟨P⟩*, nor within {b1:g} / {p1:.0%}: hertz ({DOC})")
        return (f"{scene} the cheapest that agrees with Hertz is {m0}{_speed(m0)} within "
                f"{b0:g} in β and {p0:.0%} in ⟨P⟩*, {m1}{_speed(m1)} within {b1:g} / "
                f"{p1:.0%} ({DOC}; speed-ups of the paper-scale point, u = 0.1)")

    def verdict(self) -> str:
        """One line on the spec's own model: the cheapest, dearer than need be, or (a
        warning, see ``departs``) cheaper than the table allows."""
        (b0, p0), (b1, p1) = TOLERANCES
        tight, loose = self.models
        gone = self.departs()
        head = f"model {self.model} departs from Hertz at this amplitude"
        if gone == [0]:  # the looser tolerance's model is never the dearer
            return (f"{head} beyond {b0:g} in β / {p0:.0%} in ⟨P⟩* (it agrees within {b1:g} / "
                    f"{p1:.0%}): use {tight} for {b0:g} / {p0:.0%} ({DOC})")
        if gone:
            use = (tight if tight == loose else
                   f"{tight} for {b0:g} / {p0:.0%}, {loose} for {b1:g} / {p1:.0%}")
            return f"{head} beyond both tolerances: use {use} ({DOC}){self._runaway()}"
        if self.model == tight == loose:
            return f"  {self.model}, this spec's model, is the cheapest that agrees at both"
        if self.model == tight:
            return (f"  {self.model}, this spec's model, is the cheapest that agrees within "
                    f"{b0:g} / {p0:.0%}; within {b1:g} / {p1:.0%} {loose} would do, "
                    f"{_ratio(loose, self.model)} faster")
        return (f"  {self.model}, this spec's model, agrees; {tight} would too, "
                f"{_ratio(tight, self.model)} faster")


    def _runaway(self) -> str:
        """Where the spec's FPUT model may run away at this amplitude: a clause saying so."""
        u0 = RUNAWAY.get(self.model)
        if u0 is None or self.amplitude < u0:
            return ""
        return (f"; from {u0:g} its realizations may run away past the potential's barrier "
                f"(docs/STABILITY.md)")


def _ratio(fast: str, slow: str) -> str:
    return f"{SPEEDUP[fast] / SPEEDUP[slow]:.2f}×"


def _speed(model: str) -> str:
    return "" if model == REFERENCE else f" ({SPEEDUP[model]:.2f}× faster)"


def models_at(kind: str, amplitude: float) -> tuple:
    """The cheapest model that agrees with Hertz at each tolerance, for an excitation of
    ``kind`` (displacement or momentum) and amplitude u > 0 of the measured scene (the row of
    DECISION that holds it, that kind's two columns)."""
    row = [r for r in DECISION if r[0] <= amplitude][-1]
    k = 1 + 2 * KINDS.index(kind)
    return row[k:k + 2]


def no_advice_reason(spec) -> Optional[str]:
    """Why the table says nothing of a spec's scene (None: it does)."""
    if spec.model not in CHEAPEST_FIRST:
        return f"model {spec.model} (the table measures {', '.join(CHEAPEST_FIRST)})"
    if spec.chain.beads is not None:
        return f"a chain of kind {spec.chain.beads.kind} (chain.beads)"
    if spec.chain.alpha != 2.0:
        return f"α = {spec.chain.alpha:g}"
    if not spec.linear_spectrum:  # the sonic vacuum: no expansion, no linear chain
        return "F = 0"
    if spec.excitation.kind not in ("displacement", "momentum"):
        return f"a {spec.excitation.kind} excitation"
    if spec.excitation.energy is not None:
        return "an excitation given by its energy (excitation.energy)"
    if spec.excitation.overlap is not None:
        return "a bead chosen by its modes (excitation.overlap)"
    if spec.excitation.amplitude <= 0:
        return f"a negative amplitude ({spec.excitation.amplitude:g})"
    return None


def advise(spec) -> Optional[Advice]:
    """The Advice for a RunSpec, or None where no measured advice exists (other α, F = 0, a
    mode excitation, a negative amplitude: ``no_advice_reason``)."""
    if no_advice_reason(spec) is not None:
        return None
    u = float(spec.excitation.amplitude)
    return Advice(spec.excitation.kind, u, models_at(spec.excitation.kind, u), spec.model)


def advice_lines(spec) -> tuple[list, list]:
    """(lines, warnings) that ``granchain status`` prints for a spec: the advice and the
    verdict on the spec's model (a warning where it departs from Hertz), or one line saying
    that no measured advice exists."""
    a = advise(spec)
    if a is None:
        return [f"model: no measured advice for {no_advice_reason(spec)} (measured: "
                f"{MEASURED}; {DOC})"], []
    if a.departs():
        return [a.line()], [a.verdict()]
    return [a.line(), a.verdict()], []
