"""The shape of the package that docs/DESIGN.md promises: no import circle between its modules,
no module over 500 lines, no function over 80 lines of body, one list of kernel modules, and
nothing but observe/ naming an observable."""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "granular_cli"
MODULES = sorted(p for p in PKG.rglob("*.py"))


def _name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set:
    """Every granular_cli module this file imports, at the top or inside a function."""
    here = _name(path)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    out = set()
    known = {_name(p) for p in MODULES}
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("granular_cli"):
                continue
            for alias in node.names:  # "from . import observe" names a module
                sub = f"{mod}.{alias.name}"
                out.add(sub if sub in known else mod)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("granular_cli"))
    out.discard(here)
    return {m for m in out if m in known}


def test_no_import_circle():
    graph = {_name(p): _imports(p) for p in MODULES}
    # a package's __init__ that only re-exports its own modules is not a circle of theirs
    state, stack, circles = {}, [], []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                circles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not circles, "import circles: " + "; ".join(" -> ".join(c) for c in circles)


def test_the_circle_finder_finds_a_circle(tmp_path):
    a = tmp_path / "granular_cli"
    a.mkdir()
    (a / "__init__.py").write_text("")
    (a / "x.py").write_text("from .y import f\n")
    (a / "y.py").write_text("def f():\n    from .x import g\n")
    global PKG, MODULES
    old = PKG, MODULES
    PKG, MODULES = a, sorted(a.rglob("*.py"))
    try:
        with pytest.raises(AssertionError, match="granular_cli.x -> granular_cli.y"):
            test_no_import_circle()
    finally:
        PKG, MODULES = old


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PKG)))
def test_modules_and_functions_stay_small(path):
    text = path.read_text()
    assert len(text.splitlines()) <= 500, f"{path.name}: {len(text.splitlines())} lines"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0]
            start = first.end_lineno + 1 if (isinstance(first, ast.Expr) and isinstance(
                getattr(first, "value", None), ast.Constant)) else first.lineno  # skip docstring
            body = node.end_lineno - start + 1
            assert body <= 80, f"{path.name}:{node.lineno} {node.name}: {body} lines of body"


def test_one_list_of_kernel_modules():
    """The package's import hook and the cache's source hash read the same list, and every
    module with a numba kernel is on it."""
    from granular_cli import _KERNEL_MODULES
    from granular_cli._numba_cache import KERNEL_MODULES

    assert _KERNEL_MODULES == {f"granular_cli.{m}" for m in KERNEL_MODULES}
    jitted = {_name(p).split(".", 1)[1] for p in MODULES if "@njit" in p.read_text()}
    assert jitted <= set(KERNEL_MODULES), jitted - set(KERNEL_MODULES)


#: the modules of the run's machinery and the interface: they read what observe/ declares
DRIVER = ("ensemble/realization.py", "ensemble/store.py", "estimates/resources.py",
          "interface/spec.py", "ensemble/backends.py", "ensemble/pipeline.py",
          "ensemble/join.py", "ensemble/merge.py", "ensemble/checkpoint.py", "ensemble/states.py",
          "ensemble/executor.py", "ensemble/claims.py", "ensemble/files.py",
          "ensemble/outcome.py", "interface/api.py", "interface/cli.py",
          "ensemble/sweep.py", "estimates/timestep.py", "estimates/calibration.py")


def _every_observable_name() -> set:
    """Every observable variable and observe section a run file can hold, less the driver's
    own record (observe/status.py) and what is also a key of the spec's excitation (its
    ``energy``: excitation.energy is the spec's and the run file's attribute)."""
    from conftest import small_spec
    from granular_cli import observe, spec_from_dict
    from granular_cli.observe.status import RECORD, STATUS_VARIABLES
    from granular_cli.spec import ExcitationSpec

    everything = spec_from_dict(small_spec(**{
        "integration.method": "ABA864", "observe.profiles": {"times": [10]},
        "observe.gaps": {"half_width": 5, "interval": 5.0}, "observe.spacetime": {"interval": 5.0},
        "observe.velocities": {"times": [10]}, "observe.lyapunov": {"initial": "site"},
        "observe.dvd": {"times": [10]}}))
    names = set(observe.all_variables()) | set(observe.all_variables(everything))
    names |= set(observe.sections())
    names -= set(RECORD) | {v.name for v in STATUS_VARIABLES} | set(ExcitationSpec.model_fields)
    return names


def _spelled(path: Path) -> set:
    """The string constants of a module, but the names its CLI commands are given."""
    tree = ast.parse(path.read_text())
    commands = {id(a) for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, "attr", "") == "command" for a in n.args}
    return {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, str) and id(n) not in commands}


def test_only_observe_names_an_observable():
    """The driver, the store, the estimate, the spec and the interface read what observe/
    declares; none of them spells an observable's section or variable."""
    names = _every_observable_name()
    assert {"m2", "radii", "chain_hash", "energy_error", "wall_time", "lyapunov"} <= names
    for name in DRIVER:
        spelled = _spelled(PKG / name) & names
        assert not spelled, f"{name} spells {sorted(spelled)}: ask observe/ instead"


def test_the_points_per_decade_default_is_stated_once():
    """The user guide's default (50) is the spec's and the analysis's fallback for a run file
    whose spec lacks it: one constant."""
    from granular_cli import spec_from_dict
    from granular_cli.names import DEFAULT_POINTS_PER_DECADE

    assert DEFAULT_POINTS_PER_DECADE == 50
    assert spec_from_dict({}).output.points_per_decade == 50
    guide = (PKG.parent / "docs" / "USER_GUIDE.md").read_text()
    assert "| `output.points_per_decade` | 50 |" in guide
    for name in ("reduce.py", "paired.py"):
        text = (PKG / "analysis" / name).read_text()
        assert '"points_per_decade", DEFAULT_POINTS_PER_DECADE' in text


def test_every_mutation_of_the_mutation_check_applies():
    """scripts/mutation_check.py's rows name files and texts of today's code: each old text
    occurs exactly once (a row left behind by a move would stop the whole check)."""
    import importlib.util

    path = PKG.parent / "scripts" / "mutation_check.py"
    spec = importlib.util.spec_from_file_location("mutation_check", path)
    mc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mc)
    assert len(mc.MUTATIONS) >= 160
    assert mc.check_texts() == []
