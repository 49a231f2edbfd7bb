"""The ensemble store: a self-describing netCDF file (CF-1.10), written atomically.

Readable with ``xarray.open_dataset`` alone: every variable has ``units`` and ``long_name``;
the global attributes carry the resolved spec (YAML), its hash, the method, dt, the unit
conversions and the creation time.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

if TYPE_CHECKING:
    import xarray as xr

import numpy as np

from .._version import __version__
from ..physics.chain import units
from .files import atomic_write
from .. import observe
from ..observe.base import IN_TIME, NORMALIZED_TIME, Variable
from ..observe.status import RECORD
from ..interface.spec import RunSpec

# CF/UDUNITS units: every normalized quantity is dimensionless ("1"); what it is normalized by
# is said in its long_name (the conversions to SI are global attributes, see docs/MODEL.md §2).
#: name -> (dims, units, long_name) of every variable a run file can hold (from observe/)
VARIABLES = {n: (v.dims, v.units, v.long_name) for n, v in observe.all_variables().items()}


class PartsSource:
    """The finished realizations of a checkpoint, read lazily, one array at a time: the run
    file is assembled from it in bounded memory (``build_dataset`` makes dask arrays whose
    chunks are single realizations, written to netCDF one chunk at a time)."""

    def __init__(self, checkpoint, indices):
        self.ckpt = checkpoint
        self.indices = sorted(int(i) for i in indices)

    def __iter__(self):
        return iter(self.indices)

    def __contains__(self, i) -> bool:
        return i in set(self.indices)

    def __len__(self) -> int:
        return len(self.indices)

    def member(self, i: int, name: str) -> np.ndarray:
        return self.ckpt.member(i, name)

    def members(self, i: int, names) -> dict:
        return self.ckpt.members(i, names)


class _PartsVariable:
    """One variable of a PartsSource as an array-like (realization first) that reads only the
    realizations it is sliced at: dask.array.from_array of it makes one-realization chunks
    whose reads fuse with their writes (nothing accumulates)."""

    def __init__(self, src: PartsSource, which, name: str, shape: tuple, dtype):
        self.src, self.which, self.name = src, list(which), name
        self.shape = (len(self.which), *shape)
        self.dtype = np.dtype(dtype)
        self.ndim = len(self.shape)

    def __getitem__(self, key):
        key = key if isinstance(key, tuple) else (key,)
        rows = range(len(self.which))[key[0]]
        rows = [rows] if isinstance(rows, int) else list(rows)
        block = np.stack([np.asarray(self.src.member(self.which[k], self.name), self.dtype)
                          for k in rows]) if rows else np.zeros((0, *self.shape[1:]), self.dtype)
        block = block[(slice(None), *key[1:])]
        return block[0] if isinstance(key[0], (int, np.integer)) else block


class _MemorySource:
    """{index: observables} held in memory (ensemble.run_realizations)."""

    def __init__(self, results: Mapping[int, dict]):
        self.results = results
        self.indices = sorted(int(i) for i in results)

    def __iter__(self):
        return iter(self.indices)

    def __contains__(self, i) -> bool:
        return i in self.results

    def member(self, i: int, name: str) -> np.ndarray:
        return self.results[i][name]

    def members(self, i: int, names) -> dict:
        return {n: self.results[i][n] for n in names if n in self.results[i]}


def build_dataset(spec: RunSpec, results, source_spec: RunSpec = None,
                  extra_attrs: Mapping = None) -> xr.Dataset:
    """Assemble the per-realization observables of ``results`` into a Dataset.

    ``results``: {index: dict} in memory, or a PartsSource (a checkpoint): then every variable
    with more than one dimension is a dask array of one-realization chunks, read from the parts
    only when written or reduced; memory stays bounded whatever the number of realizations.
    ``spec`` is the spec that ran (dt resolved); ``source_spec`` the user's spec whose hash
    identifies the output (default: ``spec``).
    """
    import xarray as xr

    src = results if isinstance(results, PartsSource) else _MemorySource(results)
    sched = observe.make_schedule(spec)
    real = np.array(list(src), dtype=np.int64)
    asm = _Assembly(spec, src, real)
    coords = _base_coords(spec, sched, real)
    scalars = []
    for row in observe.active(spec):  # what each observable declares
        only = row.realizations(spec)
        which = real if only is None else [i for i in only if i in src]
        for name, (dim, values, long_name, unit) in row.coords(spec, sched, which).items():
            coords[name] = (dim, values, {"long_name": long_name, "units": unit})
        shapes = row.shapes(spec, sched)
        for v in row.variables(spec):
            if len(v.dims) == 1:
                scalars.append(v)
            else:  # arrays stacked over the realizations that record them
                asm.stack(v, which, shapes[v.name])
    asm.scalars(scalars)
    return xr.Dataset(asm.data, coords=coords, attrs=_run_attrs(spec, sched, source_spec,
                                                               extra_attrs))


def _base_coords(spec: RunSpec, sched, real: np.ndarray) -> dict:
    return {
        "realization": ("realization", real,
                        {"standard_name": "realization", "long_name": "disorder realization index",
                         "units": "1"}),
        "time": ("time", sched.samples * spec.integration.dt,
                 {"long_name": "time (log-spaced samples)" + IN_TIME, "units": NORMALIZED_TIME,
                  "seconds_per_unit": units(spec.chain).time_s}),
        "bead": ("bead", np.arange(spec.chain.N + 2),
                 {"long_name": "bead index n (0 and N+1 are the walls)", "units": "1"}),
    }


class _Assembly:
    """The data variables of a run file, as the observables and the run's record declare them:
    arrays stacked over realizations (lazily from parts), and per-realization scalars read in
    one opening of each part."""

    def __init__(self, spec: RunSpec, src, real: np.ndarray):
        self.spec, self.src, self.real = spec, src, real
        self.lazy = isinstance(src, PartsSource)
        self.declared = observe.all_variables(spec)
        self.data = {}

    def put(self, name: str, arr) -> None:
        v = self.declared[name]
        self.data[name] = (v.dims, arr, {"units": v.units, "long_name": v.long_name})

    def stack(self, v: Variable, which, shape: tuple) -> None:
        src = self.src
        if not len(which):
            self.put(v.name, np.zeros((0, *shape), v.dtype))
        elif self.lazy:
            import dask.array as da

            self.put(v.name, da.from_array(_PartsVariable(src, which, v.name, shape, v.dtype),
                                           chunks=(1, *shape), asarray=False, lock=False,
                                           inline_array=True,
                                           meta=np.empty((0,) * (1 + len(shape)), v.dtype)))
        else:
            self.put(v.name, np.stack([src.member(i, v.name) for i in which]))

    def scalars(self, scalars: list) -> None:
        """The observables' per-realization scalars and the run's record (status.RECORD)."""
        names = [v.name for v in scalars] + [n for n in RECORD if n != "dt_to_try"]
        fill = {v.name: v.fill for v in scalars}
        fill["dt_used"] = self.spec.integration.dt
        # integers (a chain's hash) stay integers: a float holds only 53 of their 64 bits
        exact = {v.name: np.dtype(v.dtype) for v in scalars if np.dtype(v.dtype).kind in "iu"}
        scal = {k: [] for k in names + ["err"]}
        for i in self.real:  # one opening of each part
            got = self.src.members(i, names + [observe.ENERGY_ERROR])
            for k in names:
                value = got.get(k, fill.get(k, np.nan))
                scal[k].append(int(value) if k in exact else float(value))
            e = np.asarray(got[observe.ENERGY_ERROR])
            with np.errstate(invalid="ignore"):
                scal["err"].append(np.nanmax(np.where(np.isnan(e), -1.0, e)) if e.size else -1.0)
        col = {k: np.array(v, dtype=exact.get(k, np.float64)) for k, v in scal.items()}
        self.put("blow_up_time", col["blow_up_time"])
        for v in scalars:
            self.put(v.name, col[v.name])
        emax = np.where(np.isnan(col["blow_up_time"]), col["err"], col["blow_up_error"])
        self.put("energy_error_max", emax)
        self.put("dt_used", col["dt_used"])
        tol = self.spec.integration.energy_tolerance
        if tol is not None:
            self.put("energy_tolerance_exceeded", (~(emax <= tol)).astype(np.uint8))
            self.data["energy_tolerance_exceeded"][2]["energy_tolerance"] = tol


#: the run file's attributes that say when and how the file was made, not what it holds: a
#: resumed, grown or joined run and a fresh one of the same spec differ in these alone
#: (compute_wall_time_s: the seconds from the start of the invocation that wrote it to its
#: assembly; realizations_computed: how many of its realizations that invocation computed,
#: the others coming from the checkpoint or the run file it grew from)
PROVENANCE_ATTRS = ("history", "creation_time", "compute_wall_time_s", "realizations_computed")


def _run_attrs(spec: RunSpec, sched, source_spec, extra_attrs) -> dict:
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    return {
        "Conventions": "CF-1.10",
        "title": "granchain ensemble run",
        "source": f"granchain {__version__}",
        "granchain_version": __version__,
        "history": f"{now} granchain run",
        "creation_time": now,
        "spec": spec.to_yaml(),
        "spec_hash": (source_spec or spec).physics_hash(),
        "realization_hash": (source_spec or spec).realization_hash(),
        "model": spec.model,
        "precompression": int(spec.chain.precompression),
        "alpha": spec.chain.spread,
        **({"beads": spec.chain.beads.kind} if spec.chain.beads is not None else {}),
        "N": spec.chain.N,
        "excitation": spec.excitation.kind,
        # excitation.energy: the amplitude is each realization's (excitation_amplitude)
        **({"amplitude": spec.excitation.amplitude} if spec.excitation.energy is None
           else {"energy": spec.excitation.energy}),
        **({"overlap": spec.excitation.overlap.pick} if spec.excitation.overlap else {}),
        **{f"excitation_{k}": getattr(spec.excitation, k) for k in ("mode", "frequency")
           if getattr(spec.excitation, k) is not None},
        "n0": spec.site,
        "method": spec.integration.method,
        "dt": spec.integration.dt,
        "t_max": sched.n_steps * spec.integration.dt,
        "realizations_total": spec.ensemble.realizations,
        "seed": spec.ensemble.seed,
        **units(spec.chain).as_attrs(),
        **(dict(extra_attrs) if extra_attrs else {}),
    }


#: the dimensions that index realizations: a chunk of the file is one realization
_REALIZATION_DIMS = observe.realization_dims()


def _encoding(ds: xr.Dataset) -> dict:
    enc = {}
    for name, var in ds.data_vars.items():
        e = {"zlib": True, "complevel": 4, "shuffle": True}
        if var.ndim >= 1 and var.size > 0:
            e["chunksizes"] = tuple(1 if d in _REALIZATION_DIMS else n
                                    for d, n in zip(var.dims, var.shape))
        enc[name] = e
    return enc


def check_writable(path: str | Path) -> Path:
    """Make sure a file can be created next to ``path`` (creating its folder); raise OSError."""
    p = Path(path)
    if p.exists() and p.is_dir():
        raise IsADirectoryError(f"output '{p}' is a directory; give a file name like {p}/run.nc")
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".probe")
    os.close(fd)
    os.unlink(tmp)
    return p


CHUNK_CACHE = 4 * 1024 ** 2  # bytes of HDF5 chunk cache per variable (run files are written
#                              and reduced one realization chunk at a time: no reuse)


@contextlib.contextmanager
def chunk_cache(nbytes: int = CHUNK_CACHE):
    """Within this context the netCDF library caches ``nbytes`` of HDF5 chunks per variable:
    run files are written and reduced one realization chunk at a time, each once, so HDF5's
    default (64 MiB per variable) would only make the memory grow with R."""
    import netCDF4

    cache = netCDF4.get_chunk_cache()
    netCDF4.set_chunk_cache(nbytes, cache[1], cache[2])
    try:
        yield
    finally:
        netCDF4.set_chunk_cache(*cache)


def write_atomic(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to a temp file in the same folder, then rename it onto ``path``
    (files.atomic_write).  Dask-backed variables (a run assembled from its checkpoint)
    are computed and written one chunk (one realization) at a time."""
    def write(tmp):
        ctx = contextlib.nullcontext()
        if any(getattr(v.data, "dask", None) is not None for v in ds.variables.values()):
            import dask
            ctx = dask.config.set(scheduler="synchronous")  # one chunk in memory at a time
        with ctx, chunk_cache():  # each chunk (one realization) written once, in order
            try:
                ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
            except OSError:
                raise
            except RuntimeError as exc:  # the netCDF/HDF5 library says only "HDF error"
                raise _library_write_error(exc, Path(tmp), Path(path)) from None
    return atomic_write(path, write)


def _library_write_error(exc: Exception, tmp: Path, dest: Path) -> OSError:
    """An OSError for a failed netCDF write: ENOSPC when the file system is (nearly) full."""
    import errno
    import shutil

    try:
        free = shutil.disk_usage(tmp.parent).free
    except OSError:
        free = None
    if free is not None and free < 4 * 1024 ** 2:
        return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dest))
    return OSError(errno.EIO, f"the netCDF library failed ({exc})", str(dest))


@dataclass(frozen=True)
class RunIdentity:
    """What an existing run file says it is: its spec_hash, realization_hash (None in files
    made before it), ensemble.realizations and the realizations it holds."""

    spec_hash: str
    realization_hash: str | None
    total: int | None
    indices: tuple


def read_identity(path: str | Path) -> RunIdentity | None:
    """The RunIdentity of an existing run file, or None if it is not one (netCDF4 alone)."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            h = getattr(nc, "spec_hash", None)
            if h is None:
                return None
            total = getattr(nc, "realizations_total", None)
            real = tuple(int(i) for i in nc.variables["realization"][:])
            rh = getattr(nc, "realization_hash", None)
    except Exception:
        return None
    return RunIdentity(str(h), None if rh is None else str(rh),
                       None if total is None else int(total), real)


def read_spec_hash(path: str | Path) -> str | None:
    """The spec_hash attribute of an existing run file, or None if it is not one (read with
    netCDF4 alone: ``status`` and the skip of a complete output need no xarray)."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            h = getattr(nc, "spec_hash", None)
    except Exception:
        return None
    return str(h) if h is not None else None
