"""Sweeps: a spec with a ``sweep:`` section expands into points, each a full RunSpec.

    sweep:
      mode: product              # product (default): every combination | zip: paired lists
      excitation.amplitude: [0.01, 0.1, 1]
      chain.alpha: [1.5, 2.0]

For a sweep, ``output.path`` (or ``-o``) names a folder.  Point files are named from the swept
parameters in sweep order, ``<leaf>=<value>`` joined by ``_`` with ``.nc`` appended, where leaf
is the last part of the dotted key (the whole key, dots as ``-``, if two keys share a leaf);
e.g. ``amplitude=0.01_alpha=1.5.nc``.  Beside them, ``index.csv`` lists every point, its
parameters, its file and its status (done/total realizations).  ``select_points`` (``--point``)
keeps some points of a sweep: by index, by name, or by the value of a swept key.
"""

from __future__ import annotations

import csv
import io
import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import yaml

from ..interface.spec import RunSpec, SpecError, _Loader, read_yaml, spec_from_dict

MODES = ("product", "zip")


@dataclass(frozen=True)
class Point:
    name: str  # file stem
    params: dict  # dotted key -> value (empty for a plain spec)
    spec: RunSpec
    path: Path  # its run file


@dataclass(frozen=True)
class Plan:
    points: list  # the points to run (a selection of the sweep's, --point)
    folder: Optional[Path]  # the sweep folder, None for a plain spec
    listed: Optional[list] = None  # every point of the sweep, where ``points`` is a selection

    @property
    def is_sweep(self) -> bool:
        return self.folder is not None

    @property
    def all_points(self) -> list:
        """Every point of the sweep (index.csv lists them all), selected or not."""
        return self.points if self.listed is None else self.listed

    @property
    def index_path(self) -> Optional[Path]:
        return self.folder / "index.csv" if self.folder else None


def set_dotted(d: dict, dotted: str, value: Any) -> None:
    """d["a"]["b"]["c"] = value for dotted = "a.b.c", creating sections (SpecError if a part
    is not a section)."""
    parts = dotted.split(".")
    for p in parts[:-1]:
        nxt = d.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise SpecError(f"sweep key '{dotted}': '{p}' is not a section")
        d = nxt
    d[parts[-1]] = value


def format_value(v: Any) -> str:
    """A parameter value as sweep point names (file names) and figure legends write it:
    floats in %g (1.0 -> 1, 1e-05), booleans as YAML writes them, other values as text with
    '/' as '-' and no spaces."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v).replace("/", "-").replace(" ", "")


def expand(data: dict) -> tuple[list[dict], list[dict]]:
    """(point dicts, their swept parameters) from a raw spec dict with a ``sweep`` section."""
    sweep = dict(data.get("sweep") or {})
    base = {k: v for k, v in data.items() if k != "sweep"}
    mode = sweep.pop("mode", "product")
    if mode not in MODES:
        raise SpecError(f"sweep.mode: must be one of {', '.join(MODES)} (got {mode!r})")
    if not sweep:
        raise SpecError("sweep: give at least one dotted key with a list of values")
    for key, values in sweep.items():
        if not isinstance(values, list) or not values:
            raise SpecError(f"sweep.{key}: must be a non-empty list of values (got {values!r})")
        if key.split(".")[0] in ("output", "sweep"):
            raise SpecError(f"sweep.{key}: output and sweep keys cannot be swept")
    keys = list(sweep)
    if mode == "zip":
        lengths = {len(v) for v in sweep.values()}
        if len(lengths) != 1:
            raise SpecError(f"sweep: mode zip needs lists of equal length (got "
                            f"{', '.join(f'{k}: {len(v)}' for k, v in sweep.items())})")
        combos = list(zip(*sweep.values()))
    else:
        combos = list(itertools.product(*sweep.values()))
    dicts, params = [], []
    for combo in combos:
        d = yaml.safe_load(yaml.safe_dump(base))  # deep copy of plain data
        for k, v in zip(keys, combo):
            set_dotted(d, k, v)
        dicts.append(d)
        params.append(dict(zip(keys, combo)))
    return dicts, params


def key_labels(keys: list[str]) -> dict:
    """{dotted key: its label in point names}: the leaf, or the whole key (dots as '-') where
    two keys share a leaf."""
    leaves = [k.split(".")[-1] for k in keys]
    return {k: (k.replace(".", "-") if leaves.count(k.split(".")[-1]) > 1 else k.split(".")[-1])
            for k in keys}


def point_names(keys: list[str], params: list[dict]) -> list[str]:
    label = key_labels(keys)
    names = ["_".join(f"{label[k]}={format_value(p[k])}" for k in keys) for p in params]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise SpecError(f"sweep: two points would share the file name '{dup}.nc' "
                        f"(repeated values?)")
    return names


_NUMBER = re.compile(r"(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)")


def natural_key(path: str | Path) -> tuple:
    """Sort key of a point file name with its numbers compared as numbers:
    amplitude=1_... before amplitude=10_..., 0.01 before 0.1 before 1 before 10."""
    parts = _NUMBER.split(Path(path).name)
    return tuple((0, float(x), "") if i % 2 else (1, 0.0, x) for i, x in enumerate(parts)
                 if x != "")


_NETCDF_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def _refuse_netcdf(path: str | Path) -> None:
    """A run file given where a spec is expected: say what is expected instead."""
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError:
        return  # read_yaml says what is wrong with the path
    if head.startswith(_NETCDF_MAGIC):
        raise SpecError(f"'{path}' is a netCDF file, not a YAML spec: run, status and modes "
                        f"take the spec (or sweep) the output is made from, e.g. "
                        f"configs/quickstart.yaml (a run file keeps its spec in the attribute "
                        f"'spec')")


def parse_overrides(items) -> dict:
    """["chain.N=2000", ...] -> {"chain.N": 2000, ...}, values parsed as YAML scalars."""
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise SpecError(f"--set: expected KEY=VALUE with a dotted key (got {item!r})")
        out[key.strip()] = yaml_value(value, f"--set {item}")
    return out


def yaml_value(text: str, where: str):
    """A command line's VALUE as YAML (a number, a string, a list ...), None when empty;
    SpecError (one line) naming ``where`` for text that is not YAML."""
    if not text.strip():
        return None
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        why = str(getattr(exc, "problem", None) or "not YAML")
        raise SpecError(f"{where}: the value {text!r} is not YAML ({why}); write a number, a "
                        f"word or a list such as [1, 2]") from None


def load_plan(path: str | Path, output: Optional[str | Path] = None,
              overrides: Optional[dict] = None, points=None) -> Plan:
    """Read a spec or sweep file, apply ``overrides`` (dotted key -> value, as ``--set``),
    validate every point, resolve every output path; ``points``: keep only those points of
    the sweep (``select_points``, as ``--point``)."""
    plan = _load_plan(path, output, overrides)
    return select_points(plan, points) if points else plan


def _load_plan(path, output, overrides) -> Plan:
    _refuse_netcdf(path)
    data = read_yaml(path)
    if isinstance(data, dict) or data is None:
        data = dict(data or {})
        for key, value in (overrides or {}).items():
            if key.split(".")[0] == "sweep":
                raise SpecError(f"--set {key}: the sweep itself cannot be overridden")
            set_dotted(data, key, value)
    if not isinstance(data, dict) or "sweep" not in data:
        spec = spec_from_dict(data)
        out = Path(output if output is not None else spec.output.path)
        return Plan([Point(out.stem, {}, spec, out)], None)
    dicts, params = expand(data)
    keys = list(params[0])
    names = point_names(keys, params)
    folder = Path(output if output is not None else
                  (data.get("output") or {}).get("path", "results/sweep"))
    if folder.suffix == ".nc":
        where = "-o" if output is not None else "output.path"
        raise SpecError(f"{where}: a sweep writes a folder of point files, not one file (got "
                        f"'{folder}'); give a folder such as {folder.with_suffix('')}")
    points = []
    for name, d, prm in zip(names, dicts, params):
        try:
            spec = spec_from_dict(d)
        except SpecError as exc:
            raise SpecError(f"sweep point {name}: {exc}") from None
        points.append(Point(name, prm, spec, folder / f"{name}.nc"))
    return Plan(points, folder)


def select_points(plan: Plan, selectors) -> Plan:
    """The points of a sweep that ``selectors`` name, in sweep order (index.csv still lists
    them all).  A selector is a point's index (0-based, index.csv's ``point``), its name (its
    file's stem), or KEY=VALUE conditions joined by ',' on swept keys, dotted or as the names
    write them (``amplitude=0.1``, ``excitation.amplitude=0.1,dt=0.05``).  A selector that
    names no point, or a plain spec, is a SpecError (one line)."""
    if not plan.is_sweep:
        raise SpecError("--point: the spec is not a sweep; --point picks points of a sweep")
    keep = set()
    for sel in selectors:
        keep.update(_matching(plan, str(sel).strip()))
    return Plan([pt for k, pt in enumerate(plan.all_points) if k in keep], plan.folder,
                plan.all_points)


def _matching(plan: Plan, sel: str) -> list[int]:
    """The indices of the points one --point selector names (SpecError: none)."""
    pts = plan.all_points
    n, keys = len(pts), list(pts[0].params)
    names = [pt.name for pt in pts]
    if sel in names:
        return [names.index(sel)]
    if re.fullmatch(r"\d+", sel):
        if int(sel) >= n:
            raise SpecError(f"--point {sel}: the sweep has {n} points, 0 ... {n - 1}")
        return [int(sel)]
    label = key_labels(keys)
    of = {**{v: k for k, v in label.items()}, **{k: k for k in keys}}
    swept = ", ".join(f"{k} ({label[k]})" if label[k] != k else k for k in keys)
    conditions = []
    for cond in filter(None, sel.split(",")) if "=" in sel else ():
        key, _, value = cond.partition("=")
        if key.strip() not in of:
            raise SpecError(f"--point {sel}: '{key.strip()}' is not a swept key (swept: "
                            f"{swept})")
        parsed = yaml_value(value, f"--point {sel}")
        conditions.append((of[key.strip()], format_value(parsed)))
    hit = [k for k, pt in enumerate(pts)
           if conditions and all(format_value(pt.params[key]) == v for key, v in conditions)]
    if not hit:
        raise SpecError(f"--point {sel}: no point of the sweep matches; give an index 0 ... "
                        f"{n - 1}, a point name (e.g. {names[0]}) or KEY=VALUE of a swept key "
                        f"({swept})")
    return hit


def write_index(plan: Plan, statuses: dict) -> None:
    """index.csv of a sweep, every point (selected or not): point, parameters, file, status,
    done, total (atomic)."""
    if not plan.is_sweep:
        return
    keys = list(plan.all_points[0].params)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["point", *keys, "file", "status", "done", "total"])
    for k, pt in enumerate(plan.all_points):
        st, done, total = statuses.get(pt.name, ("pending", 0, pt.spec.ensemble.realizations))
        w.writerow([k, *[pt.params[x] for x in keys], pt.path.name, st, done, total])
    from .files import atomic_write
    atomic_write(plan.index_path, lambda tmp: Path(tmp).write_text(buf.getvalue()))
