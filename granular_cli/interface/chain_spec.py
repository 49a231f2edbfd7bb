"""The run spec's chain and what acts on it: ``chain`` (its size, material, precompression),
``chain.beads`` (the kind of chain, docs/MODEL.md §8) and ``dissipation`` (dashpots, §9).

Absent ``chain.beads``: today's chain (radii i.i.d. uniform in [R, alpha R], one material), with the same
numbers and the same hash as before the section existed.  Every check here is one line naming
the key and what is allowed; the rows of a ``file`` are read and checked here too, so that a bad
file stops the run before any work.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import List, Literal, Optional

from pydantic import Field, model_validator

from .sections import Section

#: the kinds of chain (physics/beads/: one module each, or a table of bead kinds)
BEAD_KINDS = ("radii", "masses", "contacts", "random", "periodic", "tapered", "file")
#: the paper's kind: radii i.i.d. uniform in [R, alpha R] (absent chain.beads: this one)
TODAYS = "radii"
#: the kinds drawn as today's radii, whose spread is ``alpha``
SPREAD_KINDS = (TODAYS, "masses", "contacts")
#: fractions of ``random`` must sum to 1 within this
FRACTIONS_TOLERANCE = 1e-9
#: the columns of a ``file``, in order (the first required, the others default to the chain's)
FILE_COLUMNS = ("radius_m", "density_kg_m3", "youngs_modulus_Pa", "poisson_ratio")


class BeadKindSpec(Section):
    """A kind of bead: its radius in units of chain.radius_m and its material (each key absent:
    the chain's own)."""

    radius: float = Field(1.0, gt=0, description="radius in units of chain.radius_m")
    density_kg_m3: Optional[float] = Field(None, gt=0, description="density [kg/m^3]")
    youngs_modulus_Pa: Optional[float] = Field(None, gt=0, description="elastic modulus [Pa]")
    poisson_ratio: Optional[float] = Field(None, ge=0.0, lt=0.5, description="Poisson ratio")


class DefectSpec(Section):
    """Bead ``site`` (1..N) replaced by bead kind ``kind`` (an index into ``kinds``)."""

    site: int = Field(ge=1)
    kind: int = Field(ge=0)


class BeadsSpec(Section):
    """How each realization's beads are drawn or laid out: ``kind`` and its keys."""

    kind: Literal[BEAD_KINDS] = "radii"
    kinds: Optional[List[BeadKindSpec]] = Field(None, min_length=1)
    pattern: Optional[List[int]] = Field(None, min_length=1)
    alpha: Optional[float] = Field(None, ge=1.0, le=1e3)
    fractions: Optional[List[float]] = Field(None, min_length=1)
    taper: Optional[float] = Field(None, ge=0.0, lt=1.0)
    path: Optional[str] = None
    defects: List[DefectSpec] = Field(default_factory=list)

    @model_validator(mode="after")
    def _keys_of_the_kind(self) -> "BeadsSpec":
        k, pre = self.kind, "chain.beads"
        needs = {"random": ("kinds", "fractions"), "periodic": ("kinds", "pattern"),
                 "tapered": ("taper",), "file": ("path",)}.get(k, ())
        for key in needs:
            if getattr(self, key) is None:
                raise ValueError(f"{pre}.kind {k} needs {pre}.{key}")
        owned = {"pattern": ("periodic",), "fractions": ("random",), "taper": ("tapered",),
                 "path": ("file",), "alpha": SPREAD_KINDS}
        for key, kinds in owned.items():
            if getattr(self, key) is not None and k not in kinds:
                raise ValueError(f"{pre}.{key} is a key of kind {' or '.join(kinds)} (got "
                                 f"kind {k})")
        n = len(self.kinds or ())
        for j, index in enumerate(self.pattern or ()):
            if not 0 <= index < n:
                raise ValueError(f"{pre}.pattern[{j}] = {index} has no bead kind (kinds: "
                                 f"0..{n - 1})")
        if self.fractions is not None:
            if len(self.fractions) != n:
                raise ValueError(f"{pre}.fractions has {len(self.fractions)} entries for {n} "
                                 f"bead kinds: give one per kind")
            if any(not (math.isfinite(f) and f >= 0) for f in self.fractions):
                raise ValueError(f"{pre}.fractions must be finite and >= 0 (got "
                                 f"{self.fractions})")
            if abs(sum(self.fractions) - 1.0) > FRACTIONS_TOLERANCE:
                raise ValueError(f"{pre}.fractions sum to {sum(self.fractions):.12g}, not 1")
        if self.defects and k in ("masses", "contacts"):
            raise ValueError(f"{pre}.defects replace beads by kinds of their own material; "
                             f"kind {k} has none (use kind radii, random, periodic, tapered "
                             f"or file)")
        for j, d in enumerate(self.defects):
            if not d.kind < n:
                raise ValueError(f"{pre}.defects[{j}].kind = {d.kind} has no bead kind "
                                 f"(kinds: {'0..' + str(n - 1) if n else 'none given'})")
        return self

    def is_todays(self, alpha: float) -> bool:
        """Whether this is the paper's chain as the spec would have it without the section:
        kind radii, no defects, the chain's own alpha."""
        return self.kind == TODAYS and not self.defects and self.alpha in (None, alpha)

    def check_overlap(self) -> None:
        """excitation.overlap turns a drawn chain: today's kind alone (ValueError, one line)."""
        if self.kind != TODAYS:
            raise ValueError(f"excitation.overlap turns a chain drawn as {TODAYS}; "
                             f"chain.beads.kind {self.kind} is laid out as given: use "
                             f"excitation.site")

    def check_chain(self, N: int) -> None:
        """The checks that need N: defect sites in 1..N, a file of N rows that all parse."""
        for j, d in enumerate(self.defects):
            if not 1 <= d.site <= N:
                raise ValueError(f"chain.beads.defects[{j}].site must be in 1..N = 1..{N} "
                                 f"(got {d.site})")
        if self.kind == "file":
            rows = read_bead_file(self.path)
            if len(rows) != N:
                raise ValueError(f"chain.beads.path '{self.path}' has {len(rows)} bead rows "
                                 f"for chain.N = {N}: give one row per bead")


def read_bead_file(path: str) -> list[tuple]:
    """The rows of a bead file: one bead a line, comma- or space-separated, columns
    FILE_COLUMNS (radius_m required; a missing column, or an empty field between commas: the
    chain's own); blank lines and lines starting with '#' skipped, and a first line of column
    names (whatever they are called).  ValueError (one
    line, naming the row) where a row does not parse."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ValueError(f"chain.beads.path '{path}' cannot be read "
                         f"({exc.strerror or exc})") from None
    rows, header_seen = [], False
    where = (lambda number: f"chain.beads.path '{path}' line {number} "  # noqa: E731
             f"(bead {len(rows) + 1})")  # a line of the file (header, comments counted)
    for number, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        # comma-separated: an empty field is a missing column; else whitespace-separated
        fields = [f.strip() for f in s.split(",")] if "," in s else s.split()
        try:
            values = [None if f == "" else float(f) for f in fields]
        except ValueError:
            if not rows and not header_seen and not any(_number(f) for f in fields):
                header_seen = True  # a first line of column names
                continue
            raise ValueError(f"{where(number)}: not numbers ({s!r}); columns: "
                             f"{', '.join(FILE_COLUMNS)}") from None
        if not 1 <= len(values) <= len(FILE_COLUMNS) or values[0] is None:
            raise ValueError(f"{where(number)}: {len(values)} columns; "
                             f"give 1 to {len(FILE_COLUMNS)} (radius_m first): "
                             f"{', '.join(FILE_COLUMNS)}")
        given = [v for v in values if v is not None]
        ok = (values[0] > 0 and all(v > 0 for v in values[1:3] if v is not None)
              and (len(values) < 4 or values[3] is None or 0 <= values[3] < 0.5))
        if not ok or not all(math.isfinite(v) for v in given):
            raise ValueError(f"{where(number)}: radius, density and "
                             f"modulus must be > 0 and the Poisson ratio in [0, 0.5) "
                             f"(got {s!r})")
        rows.append(tuple(values) + (None,) * (len(FILE_COLUMNS) - len(values)))
    return rows


def _number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def file_sha256(path: str) -> str:
    """The sha256 of a bead file's bytes: part of the spec's identity (another file, another
    chain)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


#: chain.alpha where not given: the paper's spread
DEFAULT_ALPHA = 2.0


class ChainSpec(Section):
    N: int = Field(20000, ge=1, description="number of mobile beads; walls 0 and N+1 are added")
    alpha: float = Field(DEFAULT_ALPHA, ge=1.0, le=1e3,
                         description="radii uniform in [R, alpha*R]")
    precompression: bool = Field(True, description="false: F = 0 (sonic vacuum)")
    radius_m: float = Field(0.01, gt=0, description="reference radius R [m]")
    force_N: float = Field(1.0, gt=0, description="static precompression force F [N]")
    youngs_modulus_Pa: float = Field(193e9, gt=0, description="elastic modulus E [Pa]")
    poisson_ratio: float = Field(0.3, ge=0.0, lt=0.5, description="Poisson ratio nu")
    density_kg_m3: float = Field(8000.0, gt=0, description="bead density rho [kg/m^3]")
    beads: Optional[BeadsSpec] = Field(None, description="the kind of chain (absent: radii "
                                                         "uniform in [R, alpha R])")

    @model_validator(mode="after")
    def _todays_chain(self) -> "ChainSpec":
        """The paper's kind with nothing else (BeadsSpec.is_todays) is today's chain: no beads
        section, the same text, hash and run file."""
        if self.beads is not None and self.beads.is_todays(self.alpha):
            self.beads = None
        return self

    def unused(self) -> list[str]:
        """Warnings of keys given that the chain does not use: chain.alpha other than the
        default where the kind draws no radii.  A warning, not a refusal: run files of such
        specs exist, and their specs are read again (merges, growth, plots)."""
        kind = self.beads.kind if self.beads is not None else TODAYS
        if kind in SPREAD_KINDS or self.alpha == DEFAULT_ALPHA:
            return []
        return [f"chain.alpha = {self.alpha:g} is not used: it is the spread of radii drawn in "
                f"[R, alpha R] (chain.beads.kind {' or '.join(SPREAD_KINDS)}), and kind {kind} "
                f"draws none; remove it"]

    @property
    def spread(self) -> float:
        """The spread alpha of a chain drawn as today's radii (chain.beads.alpha, else
        chain.alpha)."""
        b = self.beads
        return b.alpha if b is not None and b.alpha is not None else self.alpha

    @property
    def reference_radius(self) -> float:
        """R~ in units of chain.radius_m, the radius of the bead the normalized units refer
        to (docs/MODEL.md §2, §8): the mean radius (spread + 1) / 2 of a chain drawn as
        today's radii, else radius_m itself (a bead of the chain's own material and radius)."""
        b = self.beads
        if b is None or b.kind in SPREAD_KINDS:
            return 0.5 * (self.spread + 1.0)
        return 1.0


#: dissipation.kind: linear dashpots, or Kuwabara-Kono's viscoelastic Hertz contact
DISSIPATION_KINDS = ("dashpot", "kuwabara_kono")


class DissipationSpec(Section):
    """Dashpots across every closed contact, the two wall contacts included (docs/MODEL.md §9):
    the force g (du_{n-1}/dt - du_n/dt) between its two beads (``dashpot``), or
    g [delta'_n + x_n]^(1/2) (du_{n-1}/dt - du_n/dt), the overlap's square root in the normalized
    unit of length (``kuwabara_kono``, Hertz's law only)."""

    kind: Literal[DISSIPATION_KINDS] = "dashpot"
    gamma: float = Field(ge=0.0, description="g, normalized by m~ omega~_c")

    @property
    def root(self) -> bool:
        """Is each dashpot weighted by the square root of its overlap (Kuwabara-Kono)?"""
        return self.kind == "kuwabara_kono"
