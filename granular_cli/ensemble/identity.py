"""Every identity and hash rule, in one place, with its compatibility with older files.

What a file's numbers depend on decides whether two files (or a file and a spec) may be mixed:

- ``physics_hash(spec)``: the resolved spec without what does not change a number (output
  path, the walls warning's expectation, the window, where realizations ran, when states are
  saved, ``retries`` where absent) — the run file's ``spec_hash``; it counts the realizations;
- ``realization_hash(spec)``: the same without ``ensemble.realizations`` and ``subset``
  (realization i of R = 100 is realization i of R = 200): the identity of checkpoint parts and
  states, and the run file's ``realization_hash``;
- ``count_hashes(spec, counts)``: the physics_hash at other counts, which files made before
  realization_hash carried as their only identity;
- ``modes_hash(spec, shapes)``: what a modes file's numbers depend on (the chains, not the law);
- the chain's hash (physics/chain.py: ``Chain.hash``, recorded per realization as
  ``chain_hash``): the beads, whatever the law, checked by pairing, merges and growth;
- the engine's (the spec's ``integration.engine``, or one given): an engine bit-identical
  across machines (engines/: the numba CPU engine) adds nothing, so that every file made before
  engines had a name keeps its hash; one that is not adds its name, so that its realizations
  are never mixed with another engine's under one hash.

Compatibility: the spec's text leaves out sections and keys added later where they are absent
(spec.RunSpec._dump), and the identity drops ``retries`` where it is 0, so that the specs of
earlier versions keep their text and hash (tests/test_mode_sites.py, test_tolerance.py).
"""

from __future__ import annotations

import hashlib
import json
from typing import Iterable, Optional

# "RunSpec" (spec.py) and "Engine" (engines/base.py) are named in annotations only: the spec
# calls these functions, so this module imports neither (no circle)

#: the layout of a modes file (part of its hash: a file of another layout is not reused)
MODES_FORMAT = 1


def sha256_of(d: dict) -> str:
    """The hash of a plain-data identity: sha256 of its JSON with sorted keys."""
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


def engine_identity(engine: Optional["Engine"]) -> dict:
    """What an engine adds to an identity: nothing where its numbers are bit-identical across
    machines (and to every other such engine), else its name."""
    if engine is None or engine.bit_identical:
        return {}
    return {"engine": engine.name}


def spec_identity(spec: "RunSpec", engine: Optional["Engine"] = None) -> dict:
    """The resolved spec as plain data, without what does not change a number; the engine's
    share (engine_identity) of ``engine``, else of the spec's integration.engine."""
    d = spec._dump()
    d["output"].pop("path", None)
    d["output"].pop("walls", None)  # what the warnings expect: not the numbers
    d["integration"].pop("window", None)  # bit-identical output either way
    if not d["integration"].get("retries"):  # specs from before retries keep their hash
        d["integration"].pop("retries", None)
    d["ensemble"].pop("backend", None)  # so is where the realizations ran
    d["ensemble"].pop("scheduler", None)
    d.pop("checkpoint", None)  # when states are saved does not change the numbers
    beads = spec.chain.beads
    if beads is not None and beads.kind == "file":  # another file's rows: another chain
        from ..interface.chain_spec import file_sha256

        d["chain"]["beads"]["path_sha256"] = file_sha256(beads.path)
    named = d["integration"].pop("engine", None)  # a bit-identical engine adds nothing
    if engine is None and named is not None:
        from .engines import get_engine

        engine = get_engine(named)
    d.update(engine_identity(engine))
    return d


#: defaults that changed, key -> (the earlier default, today's): a file made with the earlier
#: one from a spec that does not write the key is of a different spec now, and the refusal says
#: how to continue it
DEFAULT_CHANGES = {"observe.lyapunov.initial": ("site", "random")}


def _flat(d: dict, pre: str = "") -> dict:
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{pre}{k}.") if isinstance(v, dict) else {f"{pre}{k}": v})
    return out


def spec_difference(here: "RunSpec", there: "RunSpec",
                    names: tuple[str, str] = ("here", "in the file")) -> str:
    """The first key (dotted, sorted) whose value tells two specs' identities apart, as
    "KEY: THERE in the file, HERE here" (``names``: how to call the two; the ensemble's count
    and subset aside: they make no other spec); where a default changed between them
    (DEFAULT_CHANGES), how to go on with the older one.  "their specs differ" where only a
    field the identity does not show does."""
    fa, fb = _flat(spec_identity(here)), _flat(spec_identity(there))
    for k in sorted(set(fa) | set(fb)):
        if k in ("ensemble.realizations", "ensemble.subset") or fa.get(k) == fb.get(k):
            continue
        text = f"{k}: {fb.get(k)} {names[1]}, {fa.get(k)} {names[0]}"
        if DEFAULT_CHANGES.get(k) == (fb.get(k), fa.get(k)):
            section, leaf = k.rsplit(".", 1)
            text += (f" ({fa.get(k)} is the default now, {fb.get(k)} was before: where the "
                     f"spec does not say, write {leaf}: {fb.get(k)} under {section} to go on "
                     f"with it)")
        return text
    return "their specs differ"


def physics_hash(spec: "RunSpec", engine: Optional["Engine"] = None) -> str:
    return sha256_of(spec_identity(spec, engine))


def realization_hash(spec: "RunSpec", engine: Optional["Engine"] = None) -> str:
    d = spec_identity(spec, engine)
    d["ensemble"].pop("realizations", None)
    d["ensemble"].pop("subset", None)
    return sha256_of(d)


def count_hashes(spec: "RunSpec", counts: Iterable[Optional[int]],
                 engine: Optional["Engine"] = None) -> set[str]:
    out = set()
    for R in {c for c in counts if c is not None}:
        d = spec_identity(spec, engine)
        d["ensemble"]["realizations"] = int(R)
        d["ensemble"].pop("subset", None)
        out.add(sha256_of(d))
    return out


def modes_hash(spec: "RunSpec", shapes: bool) -> str:
    """sha256 of what the numbers of a modes file depend on: the chain section, the seed, the
    number of realizations, whether it holds the shapes, and excitation.overlap with the kind
    where given (it turns the chains); the model does not matter: harmonic and Hertz with
    F > 0 share the spectrum.  Keys added later (chain.beads) count only where given, as in
    the spec's text: a modes file of an earlier version keeps its hash."""
    d = spec._dump()
    key = {"chain": d["chain"], "seed": d["ensemble"]["seed"],
           "realizations": d["ensemble"]["realizations"], "shapes": bool(shapes),
           "format": MODES_FORMAT}
    if spec.excitation.overlap is not None:  # the chains are turned: the bead it picks, its kind
        key["overlap"] = d["excitation"]["overlap"]
        key["overlap_kind"] = spec.excitation.kind
    return sha256_of(key)
