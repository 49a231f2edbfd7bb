"""Realizations carried between run files and checkpoints: a run file read back as the parts
it was assembled from (an ensemble that grows reuses its file), and ``granchain merge``: runs
of the same physics made apart (other machines, ``ensemble.subset``) joined into one run file
equal to a one-machine run of the union.

A run file holds everything of a realization's part but two numbers it derives from them:
``blow_up_error`` (the file's ``energy_error_max`` where the realization blew up, else NaN)
and ``dt_to_try`` (realization.suggest_dt of them); both are recomputed here, so the parts
read back give the same run file, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .files import VersionMismatch
from .._version import __version__
from .. import observe
from .checkpoint import Checkpoint, OutputLock, parts_folder
from ..observe.radii import CHAIN_HASH, NO_HASH, RADII
from ..observe.status import SUGGEST_DT_TOLERANCE
from .identity import spec_difference
from ..interface.spec import RunSpec, SpecError, spec_from_dict

#: what the run file derives and a part does not hold
_DERIVED = ("energy_error_max", "energy_tolerance_exceeded")
#: beside the parts of a run whose dt was chosen (dt: auto): the spec it was run from and the
#: run file's attributes of that choice, so that its checkpoint merges like its run file
SOURCE_FILE = "source.json"


@dataclass
class RunInput:
    """A run file or a checkpoint, as a source of realizations: the spec that ran, the spec it
    was run from (dt: auto restored), the attributes of an automatic dt, its realizations."""

    path: Path
    ran: RunSpec
    source: RunSpec
    indices: list
    part: Callable[[int], dict]
    extras: dict = field(default_factory=dict)
    close: Callable[[], None] = lambda: None


def _source_of(ran: RunSpec, dt_auto: bool) -> RunSpec:
    if not dt_auto:
        return ran
    d = ran.model_dump(mode="json")
    d["integration"]["dt"] = "auto"
    return spec_from_dict(d)


class RunFileSpecError(SpecError):
    """A run file whose spec this code does not validate (one line, exit 2)."""


def open_run_file(path: Path) -> Optional[RunInput]:
    """A granchain run file as a RunInput (None: not one)."""
    import netCDF4
    import yaml

    try:
        nc = netCDF4.Dataset(path)
    except Exception:
        return None
    written = str(getattr(nc, "granchain_version", "")) if "spec" in nc.ncattrs() else ""
    if written and written != __version__:  # never mix two codes' realizations (checkpoint.py)
        nc.close()
        raise VersionMismatch(f"run file '{path}' was written by granchain {written}, this is "
                              f"{__version__}: its realizations are not mixed with this "
                              f"version's; give another -o PATH, or --force to compute them "
                              f"again")
    try:
        nc.set_auto_maskandscale(False)
        try:
            ran = spec_from_dict(yaml.safe_load(nc.getncattr("spec")))
        except SpecError as exc:  # a run file, but of a spec this code refuses: say so
            raise RunFileSpecError(f"run file '{path}' holds a spec this granchain does not "
                                   f"read ({exc})") from None
        rows = {d: {int(i): k for k, i in enumerate(nc.variables[d][:])}
                for d in observe.realization_dims() if d in nc.variables}
        extras = {k: nc.getncattr(k) for k in nc.ncattrs() if k.startswith("dt_auto")
                  or k.startswith("dt_pilot")}
    except RunFileSpecError:
        nc.close()
        raise
    except Exception:
        nc.close()
        return None
    return RunInput(Path(path), ran, _source_of(ran, bool(extras.get("dt_auto"))),
                    sorted(rows["realization"]), lambda i: _file_part(nc, ran, rows, i),
                    extras, nc.close)


def _file_part(nc, ran: RunSpec, rows: dict, i: int) -> dict:
    """Realization i's part as the run that wrote the file saved it."""
    from .realization import suggest_dt
    from ..numerics.methods import get_method

    out = {}
    for name, v in observe.all_variables(ran).items():
        if name in _DERIVED or name not in nc.variables:
            continue
        k = rows.get(v.dims[0], {}).get(i)
        if k is not None:
            out[name] = np.asarray(nc.variables[name][k], dtype=v.dtype)
    emax = float(nc.variables["energy_error_max"][rows["realization"][i]])
    blown = np.isfinite(out["blow_up_time"])
    out["blow_up_error"] = np.array(emax if blown else np.nan)
    out["dt_to_try"] = np.array(suggest_dt(float(out["dt_used"]), emax, SUGGEST_DT_TOLERANCE,
                                           get_method(ran.integration.method).order)
                                if blown else np.nan)
    return out


def record_source(ckpt: Checkpoint, source: RunSpec, extra: dict) -> None:
    """Keep in the checkpoint what a run file of its parts holds besides the spec that ran:
    the spec it was run from and the attributes of an automatic dt (``extra``; nothing to keep
    where there are none)."""
    import json

    from .files import atomic_write

    if not extra:
        return
    text = json.dumps({"spec": source.model_dump(mode="json"), "attrs": dict(extra)})
    atomic_write(ckpt.folder / SOURCE_FILE, lambda t: Path(t).write_text(text))


def _recorded_source(folder: Path, ran: RunSpec) -> tuple[RunSpec, dict]:
    """(the spec the checkpoint's run was run from, its attributes of an automatic dt):
    record_source's, else the spec that ran and none."""
    import json

    try:
        d = json.loads((folder / SOURCE_FILE).read_text())
        attrs = dict(d["attrs"])
        if not all(isinstance(v, (str, int, float)) for v in attrs.values()):
            raise ValueError("an attribute that is not a number or a text")
        return spec_from_dict(d["spec"]), attrs
    except FileNotFoundError:
        return ran, {}
    except (OSError, ValueError, KeyError, TypeError, SpecError):
        raise SpecError(f"merge: '{folder / SOURCE_FILE}' is unreadable; merge the run file "
                        f"of that run instead, or run it again") from None


def open_checkpoint(path: Path) -> Optional[RunInput]:
    """The finished realizations of a checkpoint (its folder, or the run file it is beside)
    as a RunInput (None: not one); parts that fail their verification are left out."""
    import yaml

    folder = Path(path)
    if not (folder / "spec_hash").exists():
        folder = parts_folder(Path(path))
    if not (folder / "spec_hash").exists() or not folder.name.endswith(".parts"):
        return None
    output = folder.parent / folder.name[1:-len(".parts")]
    probe = Checkpoint(output, "")
    try:
        ran = spec_from_dict(yaml.safe_load((folder / "spec.yaml").read_text()))
    except (OSError, SpecError, yaml.YAMLError):
        return None
    ck = Checkpoint(output, probe.stored_hash() or "", discard_other_versions=True,
                    accepted=probe.stored_hashes())
    done = sorted(ck.scan(move_bad=False))
    source, extras = _recorded_source(folder, ran)
    return RunInput(folder, ran, source, done, ck.load, extras)


def open_input(path) -> RunInput:
    """A run file or a checkpoint; SpecError (one line) if it is neither."""
    p = Path(path)
    got = (open_run_file(p) if p.is_file() else None) or open_checkpoint(p)
    if got is None:
        what = "not a granchain run file" if p.is_file() else "neither a run file nor a checkpoint"
        raise SpecError(f"merge: '{p}' is {what}")
    return got


def _same(a: dict, b: dict) -> bool:
    return set(a) == set(b) and all(
        np.asarray(a[k]).dtype == np.asarray(b[k]).dtype and np.asarray(a[k]).shape ==
        np.asarray(b[k]).shape and np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes()
        for k in a)


def check_chain(inp: RunInput, i: int, part: dict) -> None:
    """SpecError (one line) where realization i of ``inp`` ran another chain than this code
    draws for its spec: its recorded chain_hash (observe/radii.py) against the hash of
    initial.make_chain.  A part that records none (a file from before chain_hash) is checked
    by its radii, and given the hash of the chain it ran (so that it merges with parts that
    hold one)."""
    from ..physics.initial import make_chain

    drawn = make_chain(inp.ran, i)
    recorded = part.get(CHAIN_HASH)
    if recorded is None or int(recorded) == NO_HASH:
        same = np.array_equal(np.asarray(part.get(RADII)), drawn.radii)
        what = f"its {RADII}"
    else:
        same = int(recorded) == drawn.hash
        what = f"chain hash {int(recorded)}, this granchain's {drawn.hash}"
    if not same:
        raise SpecError(f"realization {i} of '{inp.path}' ran another chain ({what}) than "
                        f"this granchain draws for its spec: its realizations are not mixed "
                        f"with this code's; compute them again (granchain run with another "
                        f"-o PATH, or --force)")
    part[CHAIN_HASH] = np.array(drawn.hash, dtype=np.int64)


def import_parts(ckpt: Checkpoint, inp: RunInput, indices, have: set) -> list[int]:
    """Save the realizations ``indices`` of ``inp`` as parts of ``ckpt``; one already in
    ``have`` must be bit-equal (SpecError naming it).  Returns those saved."""
    saved = []
    for i in indices:
        part = inp.part(i)
        check_chain(inp, i, part)
        if i in have:
            if not _same(part, ckpt.load(i)):
                raise SpecError(f"merge: realization {i} of '{inp.path}' differs from the one "
                                f"already merged; runs of the same physics must agree bit for "
                                f"bit (made with another granchain, numpy or numba, or another "
                                f"kind of CPU?)")
            continue
        ckpt.save(i, part)
        have.add(i)
        saved.append(i)
    return saved


def _union_specs(inputs: list, union: list) -> tuple[RunSpec, RunSpec]:
    """(the spec that ran, the spec it was run from) of a one-machine run of ``union``: the
    first input's, with the realizations of the union (and a subset where the union is not
    0..R-1)."""
    R = max(max(i.ran.ensemble.realizations for i in inputs), union[-1] + 1)
    missing = sorted(set(range(union[0], union[-1] + 1)) - set(union))
    if missing:
        raise SpecError(f"merge: the runs hold realizations {union[0]}..{union[-1]} but not "
                        f"{missing[0]}" + (f" (and {len(missing) - 1} more)" if missing[1:] else "")
                        + "; a merged run holds a range of realizations: merge the missing "
                          "ones too")
    out = []
    for spec in (inputs[0].ran, inputs[0].source):
        d = spec.model_dump(mode="json")
        d["ensemble"]["realizations"] = R
        d["ensemble"]["subset"] = None if union == list(range(R)) else [union[0], union[-1] + 1]
        out.append(spec_from_dict(d))
    return out[0], out[1]


def merge(paths, output) -> tuple[Path, int]:
    """Merge run files or checkpoints of the same physics into the run file ``output``; returns
    (path, realizations).  SpecError (one line, nothing written) when the physics differs,
    an overlap is not bit-equal, or the union has a gap."""
    output = Path(output)
    _check_free(output)
    inputs = [open_input(p) for p in paths]
    try:
        key = inputs[0].ran.realization_hash()
        for inp in inputs[1:]:
            if inp.ran.realization_hash() != key:
                raise SpecError(f"merge: '{inp.path}' is a run of other physics than "
                                f"'{inputs[0].path}' ("
                                f"{spec_difference(inp.ran, inputs[0].ran, _NAMES)})")
        union = sorted(set().union(*(i.indices for i in inputs)))
        if not union:
            raise SpecError("merge: the inputs hold no finished realization")
        ran, source = _union_specs(inputs, union)
        _merge_into(output, inputs, union, key, ran, source)
    except OSError as exc:
        from .outcome import storage_failure

        raise storage_failure(exc, output) from None
    finally:
        for inp in inputs:
            inp.close()
    return output, len(union)


_NAMES = ("in this one", "in the first")  # spec_difference's names of two inputs


def _check_free(output: Path) -> None:
    """SpecError (one line) unless ``output`` and its checkpoint are absent."""
    from .store import read_spec_hash

    if output.exists() and read_spec_hash(output) is None:
        raise SpecError(f"merge: output '{output}' exists and is not a granchain run file")
    if output.exists() or parts_folder(output).exists():
        raise SpecError(f"merge: output '{output}' (or its checkpoint) exists; choose another -o")


def _merge_into(output: Path, inputs: list, union: list, key: str, ran: RunSpec,
                source: RunSpec) -> None:
    from .store import PartsSource, build_dataset, write_atomic

    with OutputLock(output):
        _check_free(output)  # again, holding the lock: another merge or run may have written it
        ckpt = Checkpoint(output, key).open(spec_yaml=ran.to_yaml())
        try:
            have: set = set()
            for inp in inputs:
                import_parts(ckpt, inp, inp.indices, have)
            ds = build_dataset(ran, PartsSource(ckpt, union), source_spec=source,
                               extra_attrs=inputs[0].extras)
            write_atomic(ds, output)
        finally:
            ckpt.remove()


# -- one output's realizations: its run file and its checkpoint ------------------------------

def output_state(spec: RunSpec, path: Path):
    """(state, RunIdentity) of an existing output for ``spec``: "complete" (the same
    realizations' identity and exactly the spec's realizations), "reusable" (the same identity,
    other realizations: a source of those it holds), "different spec", or "not a run" (None).
    A file made before realization_hash is recognized by the spec_hash of its own count."""
    from .store import read_identity

    ident = read_identity(path)
    if ident is None:
        return "not a run", None
    same = (ident.realization_hash == spec.realization_hash() if ident.realization_hash
            else ident.spec_hash in spec.count_hashes([ident.total, spec.ensemble.realizations]))
    if not same:
        return "different spec", ident
    if set(ident.indices) == set(spec.ensemble.indices):
        return "complete", ident
    return "reusable", ident


def difference_from_file(spec: RunSpec, path: Path) -> str:
    """What tells ``spec`` apart from the spec the run file at ``path`` records
    (identity.spec_difference), or "" where the file's spec cannot be read."""
    import netCDF4
    import yaml

    try:
        with netCDF4.Dataset(path) as nc:
            text = getattr(nc, "spec", None)
        theirs = spec_from_dict(yaml.safe_load(text)) if text else None
    except (OSError, ValueError, yaml.YAMLError):  # not a spec of this version: say no more
        return ""
    return spec_difference(spec, theirs) if theirs is not None else ""


def checkpoint_for(spec: RunSpec, path: Path, force: bool = False) -> Checkpoint:
    """The checkpoint beside ``path`` for ``spec``: new files carry the realization hash; a
    folder (and its files) made before it is recognized by the spec hash of its own count."""
    ck = Checkpoint(path, spec.realization_hash(), discard_other_versions=force)
    ck.accepted |= spec.count_hashes([spec.ensemble.realizations, ck.stored_count()])
    return ck


def reuse_run_file(spec: RunSpec, path: Path, ckpt: Checkpoint, done: set) -> list[int]:
    """Read the realizations of the run file at ``path`` (of the same realizations' identity,
    another count) back as parts of ``ckpt``, all of them: those the spec asks for are reused,
    the others are kept beside the new file (a lowered count loses nothing).  Adds to
    ``done`` those of the spec; returns the indices read back."""
    state, _ = output_state(spec, path) if path.exists() else ("absent", None)
    if state != "reusable":
        return []
    inp = open_run_file(path)
    if inp is None:
        return []
    try:
        have = set(ckpt.present())
        import_parts(ckpt, inp, [i for i in inp.indices if i not in have], have)
    finally:
        inp.close()
    done |= set(inp.indices) & set(spec.ensemble.indices)
    return inp.indices
