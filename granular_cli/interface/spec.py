"""The YAML run spec: typed, validated models, loading and one-line error messages.

A spec is validated completely before any work starts.  Every key, its meaning, default and
allowed values is documented in the README ("Run spec keys").  Amplitudes, times and lengths in
``excitation`` / ``integration`` / ``observe`` are in the paper's normalized units
(docs/MODEL.md §2): time in 1/omega_c, displacement in delta~ (the static overlap of two
mean-radius beads).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import yaml
from pydantic import (BaseModel, Field, ValidationError, create_model, field_validator,
                      model_serializer, model_validator)

from .. import observe
from .errors import GranchainError, validation_message
from .names import (BACKENDS, DEFAULT_POINTS_PER_DECADE, EXIT_BAD_INPUT, METHOD_NAMES,
                    MODEL_NAMES)
from .chain_spec import ChainSpec, DissipationSpec  # noqa: F401 (names of the spec)
from .sections import Section as _Section


class SpecError(GranchainError, ValueError):
    """An invalid spec or option.  ``str(err)`` is one line naming the key and what is allowed."""

    exit_code = EXIT_BAD_INPUT


class OverlapSpec(_Section):
    """Choose the excited bead by its overlap with the highest-frequency modes (docs/MODES.md,
    "Beads chosen by their modes")."""

    band: float = Field(0.1, gt=0.0, le=1.0, description="the fraction of the spectrum's top "
                                                         "modes that is the band")
    pick: Literal["most", "least"] = Field("most", description="the bead whose excitation puts "
                                           "the largest (most) or smallest (least) share of "
                                           "its linear energy into the band")
    within: int = Field(100, ge=0, description="chosen among beads |n - N//2| <= within")


class ExcitationSpec(_Section):
    kind: Literal["displacement", "momentum", "mode", "drive"] = "displacement"
    amplitude: float = Field(1.0, description="u (displacement) or du/dt (momentum), or the "
                                              "largest bead displacement of a mode, normalized")
    site: Optional[int] = Field(None, description="excited bead n0 (a mode: the origin of m2); "
                                                  "default N//2 (1 if N = 1)")
    mode: Optional[int] = Field(None, ge=1, description="kind mode: mode k = 1..N, increasing "
                                                        "frequency (docs/MODES.md)")
    frequency: Optional[float] = Field(None, gt=0, description="kind mode: the mode nearest "
                                                               "this normalized frequency")
    energy: Optional[float] = Field(None, gt=0, description="the initial state's total energy "
                                    "H (normalized): each realization's amplitude solves "
                                    "H = energy (instead of excitation.amplitude)")
    ramp: Optional[float] = Field(None, ge=0, description="kind drive: the time T over which "
                                  "the wall's amplitude ramps up smoothly from 0 (0: none)")
    overlap: Optional[OverlapSpec] = Field(None, description="kind displacement or momentum: "
                                           "the excited bead chosen by its overlap with the "
                                           "highest-frequency modes, turned to n0 = N//2")

    @field_validator("amplitude", "frequency")
    @classmethod
    def _finite_nonzero(cls, v: Optional[float]) -> Optional[float]:
        if v is not None and (not math.isfinite(v) or v == 0.0):
            raise ValueError("must be a finite non-zero number")
        return v

    @model_validator(mode="after")
    def _one_mode(self) -> "ExcitationSpec":
        if self.kind == "drive":  # the left wall moved: u_0 = a r(t) sin(w t)
            if self.frequency is None or self.frequency < 0:
                raise ValueError("kind drive needs excitation.frequency w > 0 (the wall moves "
                                 "as amplitude * r(t) * sin(w t))")
            for key in ("site", "mode", "energy", "overlap"):
                if getattr(self, key) is not None:
                    raise ValueError(f"kind drive moves the left wall, the chain starting at "
                                     f"rest: excitation.{key} has no meaning there (allowed: "
                                     f"amplitude, frequency, ramp)")
            return self
        if self.ramp is not None:
            raise ValueError(f"excitation.ramp needs kind: drive (got kind {self.kind})")
        given = [k for k in ("mode", "frequency") if getattr(self, k) is not None]
        if self.kind == "mode" and len(given) != 1:
            raise ValueError("kind mode needs exactly one of excitation.mode (1..N) and "
                             f"excitation.frequency (got {' and '.join(given) or 'neither'})")
        if self.kind != "mode" and given:
            raise ValueError(f"excitation.{given[0]} needs kind: mode (got kind "
                             f"{self.kind})")
        if self.energy is not None and "amplitude" in self.model_fields_set:
            raise ValueError("give excitation.energy or excitation.amplitude, not both (the "
                             "energy fixes each realization's amplitude)")
        if self.overlap is not None:
            if self.kind == "mode":
                raise ValueError("excitation.overlap chooses a bead: it needs kind displacement "
                                 "or momentum (got kind mode)")
            if self.site is not None:
                raise ValueError("give excitation.site or excitation.overlap, not both (the "
                                 "overlap chooses the bead and turns it to n0 = N//2)")
        return self

    @model_serializer(mode="wrap")
    def _without_unset_mode(self, handler):
        """mode, frequency, energy and overlap only where given: specs without them keep their
        text and hash; with energy, no amplitude (it is solved per realization)."""
        d = handler(self)
        for k in ("mode", "frequency", "energy", "overlap"):
            if d.get(k, 0) is None:
                del d[k]
        if self.energy is not None:
            d.pop("amplitude", None)
        return d


class EnsembleSpec(_Section):
    realizations: int = Field(200, ge=1, description="number of disorder realizations")
    seed: int = Field(1, ge=0, description="base seed; realization i uses SeedSequence([seed, i])")
    backend: Literal[BACKENDS] = Field("loky", description="where realizations run")
    scheduler: Optional[str] = Field(None, description="Dask scheduler address, backend dask")
    subset: Optional[list[int]] = Field(
        None, description="[START, STOP]: this run computes realizations START..STOP-1 only")

    @field_validator("subset")
    @classmethod
    def _subset(cls, v, info):
        R = info.data.get("realizations")
        if v is not None and R is not None and (len(v) != 2 or not 0 <= v[0] < v[1] <= R):
            raise ValueError(f"must be [START, STOP] with 0 <= START < STOP <= realizations "
                             f"= {R}")
        return v

    @property
    def indices(self) -> range:
        """The realizations this run computes: START..STOP-1 of ``subset``, else all."""
        return range(*self.subset) if self.subset is not None else range(self.realizations)


class IntegrationSpec(_Section):
    method: Literal[METHOD_NAMES] = "SABA2C"
    dt: Union[Annotated[float, Field(gt=0)], Literal["auto"]] = Field(
        0.1, description="time step tau, normalized; 'auto': chosen by a pilot run")
    t_max: float = Field(10000.0, gt=0, description="final time, normalized")
    window: bool = Field(True, description="integrate only the active region (same numbers)")
    energy_tolerance: Optional[float] = Field(
        None, gt=0, lt=1, description="flag realizations whose energy error exceeds this")
    retries: int = Field(
        0, ge=0, le=6, description="rerun a realization over energy_tolerance (or blown up) "
                                   "with dt halved, up to this many times")
    engine: Optional[str] = Field(
        None, description="what advances the realizations (ensemble/engines/); absent: "
                          "numba-cpu")

    @field_validator("engine")
    @classmethod
    def _engine(cls, v):
        from ..ensemble.engines import ENGINES

        if v is not None and v not in ENGINES:
            raise ValueError(f"engine '{v}' is unknown; allowed: {', '.join(ENGINES)}")
        return v

    @field_validator("t_max", "dt")
    @classmethod
    def _finite(cls, v):
        if v != "auto" and not math.isfinite(v):
            raise ValueError("must be finite")
        return v

    @model_validator(mode="after")
    def _times(self) -> "IntegrationSpec":
        if self.retries and self.energy_tolerance is None:
            raise ValueError(f"retries: {self.retries} needs integration.energy_tolerance "
                             "(e.g. 1e-4): it reruns realizations over the tolerance")
        if self.dt == "auto":
            if self.energy_tolerance is None:
                raise ValueError("dt: auto needs integration.energy_tolerance (e.g. 1e-4)")
            return self
        if self.t_max < self.dt:
            raise ValueError(f"t_max must be >= dt (got t_max={self.t_max}, dt={self.dt})")
        if self.t_max / self.dt > 1e9:
            raise ValueError(f"t_max/dt must be <= 1e9 steps (got {self.t_max / self.dt:.3g})")
        return self

    @property
    def n_steps(self) -> int:
        if self.dt == "auto":
            raise ValueError("dt is 'auto': resolve it first (ensemble.resolve_dt)")
        return max(1, int(round(self.t_max / self.dt)))


class OutputSpec(_Section):
    path: str = Field("results/run.nc", description="netCDF output file")
    points_per_decade: int = Field(DEFAULT_POINTS_PER_DECADE, ge=1, le=10000, description="log-spaced samples per decade")
    walls: Literal["avoided", "expected"] = Field(
        "avoided", description="expected: energy is meant to reach the walls (e.g. "
                               "equipartition in a finite chain): no wall warnings")

    @model_serializer(mode="wrap")
    def _walls_when_expected(self, handler):
        """walls only where expected: earlier specs keep their text and hash."""
        d = handler(self)
        if d.get("walls") == "avoided":
            del d["walls"]
        return d


class CheckpointSpec(_Section):
    """How often a worker saves the state of its unfinished realization (not in the hash)."""

    interval: float = Field(300.0, ge=0, description="seconds of wall time between two saves "
                                                     "of a running realization's state; 0: only "
                                                     "on SIGINT/SIGTERM")

    @field_validator("interval")
    @classmethod
    def _finite(cls, v):
        if not math.isfinite(v):
            raise ValueError("must be finite")
        return v


#: the observe sections, one per observable that has one (observe/: each module declares its own)
ObserveSpec = create_model("ObserveSpec", __base__=_Section,
                           **{name: (Optional[model], None)
                              for name, (model, _) in observe.sections().items()})


def _laws() -> dict:
    from ..physics.laws import LAWS

    return LAWS


class RunSpec(_Section):
    model: Literal[MODEL_NAMES] = "hertz"
    chain: ChainSpec = ChainSpec()
    excitation: ExcitationSpec = ExcitationSpec()
    ensemble: EnsembleSpec = EnsembleSpec()
    integration: IntegrationSpec = IntegrationSpec()
    output: OutputSpec = OutputSpec()
    observe: ObserveSpec = ObserveSpec()
    dissipation: Optional[DissipationSpec] = None
    checkpoint: CheckpointSpec = CheckpointSpec()

    @model_validator(mode="after")
    def _cross_checks(self) -> "RunSpec":
        N = self.chain.N
        site = self.excitation.site
        if site is not None and not 1 <= site <= N:
            raise ValueError(f"excitation.site must be in 1..N = 1..{N} (got {site})")
        ov = self.excitation.overlap
        if ov is not None and not (1 <= N // 2 - ov.within and N // 2 + ov.within <= N):
            raise ValueError(f"excitation.overlap.within must leave the beads N//2 +- within "
                             f"inside 1..N: at most {max(0, min(N // 2 - 1, N - N // 2))} for "
                             f"N = {N} (got {ov.within})")
        beads = self.chain.beads
        if beads is not None:
            beads.check_chain(N)
            if ov is not None:
                beads.check_overlap()
        if self.excitation.kind == "drive":
            from ..numerics.methods import TANGENT_METHODS  # those without a corrector

            if self.integration.method not in TANGENT_METHODS:
                raise ValueError(f"excitation.kind drive: integration.method "
                                 f"{self.integration.method}'s corrector has no work term for "
                                 f"a moving wall; allowed: {', '.join(TANGENT_METHODS)}")
        self.law.form_for(self.chain.precompression)  # a law that needs F > 0 says why
        if not self.law.conservative:  # the energy checks compare H with H(0)
            raise ValueError(f"model: '{self.model}' does not conserve the energy, and the "
                             f"blow-up check, energy_tolerance and dt: auto compare H with "
                             f"H(0); allowed: a conservative law "
                             f"({', '.join(n for n, x in _laws().items() if x.conservative)})")
        damping = self.dissipation
        if damping is not None and damping.root and not self.law.contacts_open:
            raise ValueError(f"dissipation.kind kuwabara_kono weights each dashpot by the square "
                             f"root of its contact's overlap, which model '{self.model}' does "
                             f"not have (its contacts never open); allowed: kind dashpot, or a "
                             f"law of overlapping contacts "
                             f"({', '.join(n for n, x in _laws().items() if x.contacts_open)})")
        for row in observe.active(self):  # each observable checks its own section
            row.check(self)
        return self

    # -- derived -----------------------------------------------------------------------------
    @property
    def law(self):
        """The contact law of ``model`` (physics/laws/)."""
        from ..physics.laws import law

        return law(self.model)

    @property
    def linear_spectrum(self) -> bool:
        """Whether the chain linearized at rest has a spectrum (normal modes, a sound speed):
        the law's answer for chain.precompression (not the sonic vacuum)."""
        return self.law.has_linear_spectrum(self.chain.precompression)

    @property
    def windowed(self) -> bool:
        """Whether the active window runs: integration.window, and no dashpots (a damped run
        integrates the whole chain, docs/MODEL.md §9)."""
        return self.integration.window and self.dissipation is None

    @property
    def site(self) -> int:
        """The excited bead n0 (1-based, walls are 0 and N+1)."""
        if self.excitation.site is not None:
            return self.excitation.site
        return max(1, self.chain.N // 2)

    def _dump(self) -> dict:
        """The resolved spec as plain data; observe sections added after 0.3.0 (lyapunov,
        dvd) only where given, so that earlier specs keep their text and hash."""
        d = self.model_dump(mode="json")
        if d["integration"].get("engine", 0) is None:  # added after 0.5.0: only where given
            del d["integration"]["engine"]
        if d["ensemble"].get("subset", 0) is None:  # added after 0.4.0: only where given
            del d["ensemble"]["subset"]
        if d["chain"].get("beads", 0) is None:  # added after 0.5.0: only where given
            del d["chain"]["beads"]
        if d["excitation"].get("ramp", 0) is None:  # added after 0.5.0: only where given
            del d["excitation"]["ramp"]
        if d.get("dissipation", 0) is None:  # added after 0.5.0: only where given
            del d["dissipation"]
        for name, (_, row) in observe.sections().items():
            if not row.dump_when_absent and d["observe"].get(name, 0) is None:
                del d["observe"][name]
        return d

    def to_yaml(self) -> str:
        return yaml.safe_dump(self._dump(), sort_keys=False)

    # -- identity: the rules live in identity.py ----------------------------------------
    def physics_hash(self) -> str:
        """sha256 of the resolved spec without output.path: equal hashes mean equal files (the
        ``spec_hash`` of a run file; numbers alike on x86-64 machines with FMA: the user guide,
        "Long runs").  It counts the realizations; ``realization_hash`` does not
        (identity.physics_hash)."""
        from ..ensemble.identity import physics_hash

        return physics_hash(self)

    def realization_hash(self) -> str:
        """sha256 of what realization i's numbers depend on besides i: the physics_hash's spec
        without ensemble.realizations and ensemble.subset (realization i of R = 100 is
        realization i of R = 200).  The identity of checkpoint parts and states, and the
        ``realization_hash`` of a run file (identity.realization_hash)."""
        from ..ensemble.identity import realization_hash

        return realization_hash(self)

    def count_hashes(self, counts) -> set[str]:
        """The physics_hash of this spec with ``ensemble.realizations`` = each of ``counts``
        (None skipped) and no subset: what files made before realization_hash carried as their
        only identity (identity.count_hashes)."""
        from ..ensemble.identity import count_hashes

        return count_hashes(self, counts)

    def _identity(self) -> dict:
        """The spec as plain data without what does not change a number (identity.py)."""
        from ..ensemble.identity import spec_identity

        return spec_identity(self)


# -- loading ----------------------------------------------------------------------------------

class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e4`` (YAML 1.1 would give a string) as a float, and
    refuses a key given twice in one mapping (PyYAML would keep the last one silently)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # <<: *anchor, merged by PyYAML
                continue
            key = self.construct_object(key_node, deep=deep)
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: let PyYAML report it
                break
            if first is not None:
                raise DuplicateKey(key, first, key_node.start_mark.line + 1)
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


class DuplicateKey(yaml.YAMLError):
    def __init__(self, key, first_line: int, line: int):
        super().__init__(key, first_line, line)
        self.key, self.first_line, self.line = key, first_line, line


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def format_validation_error(err: ValidationError, model: type[BaseModel] = None) -> str:
    """One line: the first error's dotted key, what is wrong and what is allowed."""
    return validation_message(err, model or RunSpec)


EMPTY_SPEC = "the spec is empty; start from configs/quickstart.yaml"


def spec_from_dict(data: Any) -> RunSpec:
    """Validate a parsed spec (a mapping of sections).  ``{}`` is the all-defaults spec; None
    (an empty, comment-only or ``null`` YAML file) is an error."""
    if data is None:
        raise SpecError(EMPTY_SPEC)
    if not isinstance(data, dict):
        raise SpecError(f"a spec must be a YAML mapping of sections (got {type(data).__name__})")
    try:
        return RunSpec.model_validate(data)
    except ValidationError as err:
        raise SpecError(format_validation_error(err)) from None


def read_yaml(path: str | Path) -> Any:
    """The parsed YAML of a spec file.  Raises SpecError with a one-line message."""
    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise SpecError(f"spec file '{p}' does not exist") from None
    except IsADirectoryError:
        raise SpecError(f"spec file '{p}' is a directory, expected a YAML file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"spec file '{p}' cannot be read: {exc}") from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except DuplicateKey as exc:
        raise SpecError(f"spec file '{p}': key '{exc.key}' is given twice (lines "
                        f"{exc.first_line} and {exc.line}); keep one") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise SpecError(f"spec file '{p}' is not valid YAML{where}: {problem}") from None
    if data is None:
        raise SpecError(f"spec file '{p}': {EMPTY_SPEC}")
    return data


def load_spec(path: str | Path) -> RunSpec:
    """Read and validate a YAML spec file.  Raises SpecError with a one-line message."""
    data = read_yaml(path)
    if isinstance(data, dict) and "sweep" in data:
        raise SpecError(f"spec file '{path}' is a sweep; load it with load_plan")
    return spec_from_dict(data)
