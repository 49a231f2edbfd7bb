"""The errors granchain raises with one-line messages (light: no numba, no xarray).

Every error meant for the user derives from ``GranchainError`` and carries its exit code (the
user guide's table, names.py); the CLI has one handler that prints ``error: <message>`` and
exits with it.  Anything else escaping is a bug (exit 1, with its traceback).
"""

import re

from .names import EXIT_BAD_INPUT, EXIT_BUG


class GranchainError(Exception):
    """A failure with a one-line message for the user; ``exit_code`` is what the CLI returns."""

    exit_code = EXIT_BUG


class AnalysisError(GranchainError, ValueError):
    """Input that cannot be analyzed; ``str(err)`` is one line."""

    exit_code = EXIT_BAD_INPUT


# -- one line from a validation error of the spec (pydantic) -------------------------------

def _models_in(ann) -> list:
    """The pydantic models an annotation holds (itself, or inside Optional, list, Union)."""
    if isinstance(ann, type) and hasattr(ann, "model_fields"):
        return [ann]
    return [m for a in getattr(ann, "__args__", ()) for m in _models_in(a)]


def _fields_of(model: type, loc: tuple) -> list[str]:
    for part in loc[:-1]:
        if isinstance(part, int):  # an item of a list: the same model
            continue
        if not isinstance(part, str) or part not in model.model_fields:
            return []
        cand = _models_in(model.model_fields[part].annotation)
        if not cand:
            return []
        model = cand[0]
    return list(model.model_fields)


def _clean_loc(loc) -> tuple:
    """Drop pydantic's union-member tags (e.g. 'constrained-float') from an error location."""
    return tuple(p for p in loc if not (isinstance(p, str) and re.search(r"[-\[(]", p)))


def validation_message(err, model) -> str:
    """One line from a pydantic ValidationError of ``model``: the first error's dotted key,
    what is wrong and what is allowed (an unknown key: the keys allowed where it stands).  An
    unknown key is told first: a misspelt key also makes its own key missing (``gama`` for
    ``gamma``), and the missing one would hide the typo."""
    errors = err.errors()
    e = next((x for x in errors if x["type"] == "extra_forbidden"), errors[0])
    loc = _clean_loc(e["loc"])
    key = ".".join(str(p) for p in loc)
    if e["type"] == "extra_forbidden":
        allowed = _fields_of(model, loc)
        hint = f" (allowed here: {', '.join(allowed)})" if allowed else ""
        return f"unknown key '{key}'{hint}"
    msgs = []
    for other in errors:  # a union reports one error per member: join them
        if _clean_loc(other["loc"]) == loc:
            m = other["msg"]
            m = m[len("Value error, "):] if m.startswith("Value error, ") else m
            if m not in msgs:
                msgs.append(m)
    msg = "; or ".join(msgs)
    got = e.get("input")
    got_s = "" if isinstance(got, dict) else f" (got {got!r})"
    if not key or any(msg.startswith(key + c) for c in ". :["):  # the message names it
        return f"{msg}{got_s}"
    return f"{key}: {msg}{got_s}"
