"""The ensemble store: a self-describing netCDF file (CF-1.10), written atomically.

Readable with ``xarray.open_dataset`` alone: every variable has ``units`` and ``long_name``;
the global attributes carry the resolved spec (YAML), its hash, the method, dt, the unit
conversions and the creation time.
"""

from __future__ import annotations

import datetime as _dt
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

if TYPE_CHECKING:
    import xarray as xr

import numpy as np

from ._version import __version__
from .chain import units
from .checkpoint import atomic_write
from .schedule import gap_contacts, make_schedule, spacetime_beads
from .spec import RunSpec

# CF/UDUNITS units: every normalized quantity is dimensionless ("1"); what it is normalized by
# is said in its long_name (the conversions to SI are global attributes, see docs/MODEL.md §2).
NORMALIZED_TIME = "1"
NORMALIZED_ENERGY = "1"
NORMALIZED_LENGTH = "1"
NORMALIZED_VELOCITY = "1"
#: appended to the long_name of a variable in normalized units
IN_TIME = ", normalized time omega_c t (seconds: times time_unit_s)"
IN_ENERGY = ", normalized energy (joules: times energy_unit_J)"
IN_VELOCITY = ", normalized velocity in delta~ omega_c (m/s: times length_unit_m / time_unit_s)"

#: name -> (dims, units, long_name) of the per-realization variables
VARIABLES = {
    "m2": (("realization", "time"), "1",
           "second moment of the energy distribution, sum_n (n - n0)^2 h_n, in sites^2"),
    "participation": (("realization", "time"), "1",
                      "participation number P = 1 / sum_n h_n^2, in sites"),
    "center_energy": (("realization", "time"), "1",
                      "energy fraction h_n0 = E_n0 / E at the excited bead"),
    "energy": (("realization", "time"), NORMALIZED_ENERGY,
               "total energy H (the conserved Hamiltonian)" + IN_ENERGY),
    "energy_error": (("realization", "time"), "1",
                     "relative energy error |H(t) - H(0)| / H(0)"),
    "radii": (("realization", "bead"), "1", "bead radius R_n / R (R = chain.radius_m)"),
    "energy_error_max": (("realization",), "1", "largest energy_error of the realization"),
    "blow_up_time": (("realization",), NORMALIZED_TIME,
                     "time the realization blew up (energy error > 0.1 or non-finite; its later "
                     "samples are NaN), NaN if it did not" + IN_TIME),
    "wall_energy_max": (("realization",), "1",
                        "largest share of the energy within 5 beads of either wall"),
    "wall_time": (("realization",), NORMALIZED_TIME,
                  "first sample time with more than 1e-8 of the energy within 5 beads of a "
                  "wall, NaN if never" + IN_TIME),
    "dt_used": (("realization",), NORMALIZED_TIME,
                "time step of the realization: integration.dt, or dt / 2^k after k retries"
                + IN_TIME),
    "energy_tolerance_exceeded": (("realization",), "1",
                                  "1 where energy_error_max > integration.energy_tolerance"),
    "energy_profile": (("realization", "profile_time", "bead"), "1",
                       "energy fraction h_n = E_n / sum E_n"),
    "gap_open": (("realization", "gap_time", "contact"), "1",
                 "1 where contact n is open: delta_n + u_{n-1} - u_n < 0"),
    "spacetime_energy": (("map_realization", "map_time", "map_bead"), NORMALIZED_ENERGY,
                         "bead energy E_n" + IN_ENERGY),
    "velocity": (("velocity_realization", "velocity_time", "bead"), NORMALIZED_VELOCITY,
                 "bead velocity du_n/dt" + IN_VELOCITY),
}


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

    def get(self, i: int, name: str, default=None):
        try:
            return self.ckpt.member(i, name)
        except KeyError:
            return default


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

    def get(self, i: int, name: str, default=None):
        return self.results[i].get(name, default)


def build_dataset(spec: RunSpec, results, source_spec: RunSpec = None,
                  extra_attrs: Mapping = None) -> xr.Dataset:
    """Assemble the per-realization observables of ``results`` into a Dataset.

    ``results``: {index: dict} in memory, or a PartsSource (a checkpoint): then every variable
    with more than one dimension is a dask array of one-realization chunks, read from the parts
    only when written or reduced; memory stays bounded whatever the number of realizations.
    ``spec`` is the spec that ran (dt resolved); ``source_spec`` the user's spec whose hash
    identifies the output (default: ``spec``).
    """
    lazy = isinstance(results, PartsSource)
    src = results if lazy else _MemorySource(results)
    sched = make_schedule(spec)
    u = units(spec.chain)
    real = np.array(list(src), dtype=np.int64)
    N, dt = spec.chain.N, spec.integration.dt
    coords = {
        "realization": ("realization", real,
                        {"standard_name": "realization", "long_name": "disorder realization index",
                         "units": "1"}),
        "time": ("time", sched.samples * dt,
                 {"long_name": "time (log-spaced samples)" + IN_TIME, "units": NORMALIZED_TIME,
                  "seconds_per_unit": u.time_s}),
        "bead": ("bead", np.arange(N + 2),
                 {"long_name": "bead index n (0 and N+1 are the walls)", "units": "1"}),
    }
    data = {}
    o = spec.observe
    ns = sched.samples.size
    shapes = {  # one realization's array: shape, dtype
        "m2": ((ns,), np.float64), "participation": ((ns,), np.float64),
        "center_energy": ((ns,), np.float64), "energy": ((ns,), np.float64),
        "energy_error": ((ns,), np.float64), "radii": ((N + 2,), np.float64),
        "energy_profile": ((sched.profiles.size, N + 2), np.float64),
        "gap_open": ((sched.gaps.size, gap_contacts(spec).size if o.gaps else 0), np.uint8),
        "spacetime_energy": ((sched.spacetime.size,
                              spacetime_beads(spec).size if o.spacetime else 0), np.float64),
        "velocity": ((sched.velocities.size, N + 2), np.float64),
    }

    def put(name, arr):
        dims, unit, long_name = VARIABLES[name]
        data[name] = (dims, arr, {"units": unit, "long_name": long_name})

    def stack(name, which, empty_shape=None):
        shape, dtype = shapes[name]
        if not len(which):
            put(name, np.zeros(empty_shape if empty_shape is not None else (0, *shape), dtype))
        elif lazy:
            import dask.array as da

            put(name, da.from_array(_PartsVariable(src, which, name, shape, dtype),
                                    chunks=(1, *shape), asarray=False, lock=False,
                                    inline_array=True, meta=np.empty((0,) * (1 + len(shape)),
                                                                     dtype)))
        else:
            put(name, np.stack([src.member(i, name) for i in which]))

    for name in ("m2", "participation", "center_energy", "energy", "energy_error", "radii"):
        stack(name, real)
    # per-realization scalars: one small read of each part
    scal = {k: [] for k in ("blow_up_time", "wall_energy_max", "wall_time", "blow_up_error",
                            "dt_used", "err")}
    defaults = {"blow_up_time": np.nan, "wall_energy_max": 0.0, "wall_time": np.nan,
                "blow_up_error": np.nan, "dt_used": dt}
    for i in real:
        for k, d in defaults.items():
            scal[k].append(float(src.get(i, k, d)))
        e = np.asarray(src.member(i, "energy_error"))
        with np.errstate(invalid="ignore"):
            scal["err"].append(np.nanmax(np.where(np.isnan(e), -1.0, e)) if e.size else -1.0)
    for name in ("blow_up_time", "wall_energy_max", "wall_time"):
        put(name, np.array(scal[name], dtype=np.float64))
    emax = np.where(np.isnan(data["blow_up_time"][1]), np.array(scal["err"], dtype=np.float64),
                    np.array(scal["blow_up_error"], dtype=np.float64))
    put("energy_error_max", emax)
    put("dt_used", np.array(scal["dt_used"], dtype=np.float64))
    tol = spec.integration.energy_tolerance
    if tol is not None:
        put("energy_tolerance_exceeded", (~(emax <= tol)).astype(np.uint8))
        data["energy_tolerance_exceeded"][2]["energy_tolerance"] = tol

    def coord(name, values, long_name, unit="1", dim=None):
        coords[name] = (dim or name, values, {"long_name": long_name, "units": unit})

    o = spec.observe
    if o.profiles:
        coord("profile_time", sched.profiles * dt, "time of the energy profiles" + IN_TIME,
              NORMALIZED_TIME)
        stack("energy_profile", real)
    if o.gaps:
        coord("gap_time", sched.gaps * dt, "time of the gap observations" + IN_TIME,
              NORMALIZED_TIME)
        coord("contact", gap_contacts(spec), "contact n, between beads n-1 and n")
        stack("gap_open", real)
    if o.spacetime:
        mr = [i for i in o.spacetime.realizations if i in src]
        beads = spacetime_beads(spec)
        coord("map_realization", np.array(mr, np.int64), "realization of the space-time map")
        coord("map_time", sched.spacetime * dt, "time of the space-time map" + IN_TIME,
              NORMALIZED_TIME)
        coord("map_bead", beads, "bead index n of the space-time map")
        stack("spacetime_energy", mr, (0, sched.spacetime.size, beads.size))
    if o.velocities:
        vr = [i for i in o.velocities.realizations if i in src]
        coord("velocity_realization", np.array(vr, np.int64),
              "realization of the velocity snapshots")
        coord("velocity_time", sched.velocities * dt, "time of the velocity snapshots" + IN_TIME,
              NORMALIZED_TIME)
        stack("velocity", vr, (0, sched.velocities.size, N + 2))

    attrs = {
        "Conventions": "CF-1.10",
        "title": "granchain ensemble run",
        "source": f"granchain {__version__}",
        "granchain_version": __version__,
        "history": f"{_dt.datetime.now(_dt.timezone.utc).isoformat(timespec='seconds')} "
                   f"granchain run",
        "creation_time": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "spec": spec.to_yaml(),
        "spec_hash": (source_spec or spec).physics_hash(),
        "model": spec.model,
        "precompression": int(spec.chain.precompression),
        "alpha": spec.chain.alpha,
        "N": N,
        "excitation": spec.excitation.kind,
        "amplitude": spec.excitation.amplitude,
        "n0": spec.site,
        "method": spec.integration.method,
        "dt": dt,
        "t_max": sched.n_steps * dt,
        "realizations_total": spec.ensemble.realizations,
        "seed": spec.ensemble.seed,
        **u.as_attrs(),
        **(dict(extra_attrs) if extra_attrs else {}),
    }
    import xarray as xr

    return xr.Dataset(data, coords={k: v for k, v in coords.items()}, attrs=attrs)


def _encoding(ds: xr.Dataset) -> dict:
    enc = {}
    for name, var in ds.data_vars.items():
        e = {"zlib": True, "complevel": 4, "shuffle": True}
        if var.ndim >= 1 and var.size > 0:
            e["chunksizes"] = tuple(1 if d in ("realization", "map_realization",
                                               "velocity_realization") else n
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


def write_atomic(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to a temp file in the same folder, then rename it onto ``path``
    (checkpoint.atomic_write).  Dask-backed variables (a run assembled from its checkpoint)
    are computed and written one chunk (one realization) at a time."""
    import contextlib

    def write(tmp):
        ctx = contextlib.nullcontext()
        if any(getattr(v.data, "dask", None) is not None for v in ds.variables.values()):
            import dask
            ctx = dask.config.set(scheduler="synchronous")  # one chunk in memory at a time
        import netCDF4

        cache = netCDF4.get_chunk_cache()
        # each chunk (one realization) is written once, in order: a small chunk cache (HDF5's
        # default holds 64 MiB per variable) keeps the writer's memory independent of R
        netCDF4.set_chunk_cache(CHUNK_CACHE, cache[1], cache[2])
        with ctx:
            try:
                ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
            except OSError:
                raise
            except RuntimeError as exc:  # the netCDF/HDF5 library says only "HDF error"
                raise _library_write_error(exc, Path(tmp), Path(path)) from None
            finally:
                netCDF4.set_chunk_cache(*cache)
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
