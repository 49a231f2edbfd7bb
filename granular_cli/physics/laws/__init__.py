"""The contact laws, one module each (hertz, harmonic, fput3, fput4): what the spec's
``model`` names.  Every other module asks a law (``law(name)``, ``form_of(code)``) rather than
testing a model name or "precompression is false" (docs/DESIGN.md, "Add a contact law").

No numba and no numpy: the kernels compile the laws' plain functions in forces.py.
"""

from __future__ import annotations

from ...interface.names import MODEL_NAMES
from . import fput3, fput4, harmonic, hertz
from .base import AdviceRow, Form, Law

#: the law modules, in names.MODEL_NAMES' order
MODULES = (hertz, harmonic, fput3, fput4)
#: every law by its name in the spec
LAWS = {m.LAW.name: m.LAW for m in MODULES}
if tuple(LAWS) != MODEL_NAMES:  # one list of names: the spec's Literal, the CLI's help
    raise ImportError(f"laws {tuple(LAWS)} differ from names.MODEL_NAMES {MODEL_NAMES}")

#: (law, precompression) of every model code the kernels know
_FORMS = {}
for _law in LAWS.values():
    for _pre, _form in ((True, _law.form), (False, _law.sonic)):
        if _form is not None:
            if _form.code in _FORMS:
                raise ImportError(f"model code {_form.code} of '{_law.name}' is taken")
            _FORMS[_form.code] = (_law, _pre)


def law(name: str) -> Law:
    """The law of a spec's ``model``; KeyError for a name that is none."""
    return LAWS[name]


def form_of(code: int) -> tuple[Law, bool]:
    """(the law, with precompression) that a chain's model code runs."""
    return _FORMS[int(code)]


def linear_spectrum(code: int) -> bool:
    """Whether a chain of this model code has a linear spectrum at rest (not the sonic vacuum)."""
    law_, pre = form_of(code)
    return law_.form_for(pre).linear_spectrum


def with_runaway() -> tuple[str, ...]:
    """The laws whose potential has a barrier past which a contact runs away."""
    return tuple(n for n, x in LAWS.items() if x.runaway is not None)


__all__ = ["AdviceRow", "Form", "LAWS", "Law", "form_of", "law", "linear_spectrum",
           "with_runaway"]
