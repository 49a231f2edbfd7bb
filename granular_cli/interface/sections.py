"""The base of every section of the YAML run spec: strict pydantic models.

Shared by spec.py (the run's own sections) and the observables (observe/: each module declares
the ``observe`` section that asks for it), so that neither imports the other's models.
"""

from __future__ import annotations

from typing import Any, Optional

from pydantic import BaseModel, ConfigDict, model_validator


class Section(BaseModel):
    """Strict types: a boolean is not a number, a string is not a number (``N: true`` and
    ``t_max: "1e4"`` are errors); an integral float is accepted where an integer is asked
    (YAML reads ``N: 2e4`` as 20000.0)."""

    model_config = ConfigDict(extra="forbid", validate_default=True, strict=True)

    @model_validator(mode="before")
    @classmethod
    def _integral_floats(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        out = dict(data)
        for name, f in cls.model_fields.items():
            v = out.get(name)
            if f.annotation in (int, Optional[int]) and isinstance(v, float) and v.is_integer():
                out[name] = int(v)
        return out
