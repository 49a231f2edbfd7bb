"""granchain: energy transport in one-dimensional disordered granular chains.

The package by layer (docs/DESIGN.md):
    interface/  spec, sections, names, errors, api, cli: what a user writes and calls
    physics/    contact laws, kinds of chain, boundaries, the chain, its initial state, modes
    numerics/   the kernels (forces, integrators, measures), the stepper, stability limits
    observe/    one module per observable
    ensemble/   one realization, the executor, backends, engines, checkpoints, claims,
                merges, the run file, identity, sweeps
    estimates/  time step, compute time, walls forecast, resources, model advice
    analysis/, plots/
Data path: interface.spec -> physics (chain realization, initial state) -> numerics (the
stepper over the kernels) + observe -> ensemble (one realization, the realizations, the
netCDF store) -> analysis -> plots.  The CLI only parses, validates and calls the functions exported here.
The model and the numerics are described in docs/MODEL.md.  The modules' earlier top-level
names (granular_cli.spec, granular_cli.realization, ...) import the same modules (MOVED).

Nothing heavy is imported with the package itself: the names below are loaded on first use
(a module ``__getattr__``), so that ``granchain --help`` answers at Python start-up speed.
The numba kernel modules are always loaded inside ``kernel_cache()`` (their numba cache, keyed
on their sources, see _numba_cache.py), however they are imported.
"""

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys

from ._version import __version__

from ._numba_cache import KERNEL_MODULES

#: the modules that define numba functions, loaded inside kernel_cache(); physics/ (the chain,
#: the laws the kernels compile in) is hashed with them but loads without numba, so that
#: `granchain status` (the wall forecast, the advice) stays quick
_KERNEL_MODULES = frozenset(f"{__name__}.{m}" for m in KERNEL_MODULES)


class _KernelLoader(importlib.abc.Loader):
    """Executes a kernel module inside kernel_cache(); everything else as its own loader."""

    def __init__(self, loader):
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        from ._numba_cache import kernel_cache

        with kernel_cache():
            self._loader.exec_module(module)

    def __getattr__(self, name):  # get_source, get_filename, ... of the file loader
        return getattr(self._loader, name)


class _KernelFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        if fullname not in _KERNEL_MODULES:
            return None
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is not None and spec.loader is not None:
            spec.loader = _KernelLoader(spec.loader)
        return spec


if not any(isinstance(f, _KernelFinder) for f in sys.meta_path):
    sys.meta_path.insert(0, _KernelFinder())

#: a module's earlier top-level name -> where it lives now: ``import granular_cli.spec`` gives
#: the very module granular_cli.interface.spec (one object under both names)
MOVED = {
         "spec": "interface.spec",
         "sections": "interface.sections",
         "names": "interface.names",
         "errors": "interface.errors",
         "api": "interface.api",
         "cli": "interface.cli",
         "realization": "ensemble.realization",
         "backends": "ensemble.backends",
         "executor": "ensemble.executor",
         "pipeline": "ensemble.pipeline",
         "join": "ensemble.join",
         "claims": "ensemble.claims",
         "checkpoint": "ensemble.checkpoint",
         "files": "ensemble.files",
         "merge": "ensemble.merge",
         "store": "ensemble.store",
         "outcome": "ensemble.outcome",
         "schedule": "ensemble.schedule",
         "sweep": "ensemble.sweep",
         "identity": "ensemble.identity",
         "modes_pipeline": "ensemble.modes_pipeline",
         "engines": "ensemble.engines",
         "timestep": "estimates.timestep",
         "calibration": "estimates.calibration",
         "forecast": "estimates.forecast",
         "resources": "estimates.resources",
         "advice": "estimates.advice",
         "initial": "physics.initial",
         "excite": "physics.excite",
         "modes": "physics.modes",
         "chain": "physics.build",
         "forces": "numerics.forces",
         "integrators": "numerics.integrators",
         "measures": "numerics.measures",
         "stepper": "numerics.stepper",
         "stability": "numerics.stability",
}


class _AliasLoader(importlib.abc.Loader):
    def __init__(self, target: str):
        self.target = target

    def create_module(self, spec):
        module = importlib.import_module(self.target)  # the module itself, under its old name
        self._spec = module.__spec__  # importlib sets the alias's spec on it: put back below
        return module

    def exec_module(self, module):
        module.__spec__ = self._spec  # its own spec: reload() and relative imports see it

    def get_code(self, fullname):  # python -m granular_cli.cli runs the module where it is
        return compile(f"import runpy\nrunpy.run_module({self.target!r}, run_name='__main__', "
                       f"alter_sys=True)\n", f"<{fullname}>", "exec")

    def is_package(self, fullname):
        return importlib.util.find_spec(self.target).submodule_search_locations is not None


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        head, _, rest = fullname.partition(".")
        if head != __name__ or not rest:
            return None
        first, _, tail = rest.partition(".")
        if first not in MOVED:
            return None
        new = ".".join([__name__, MOVED[first]] + ([tail] if tail else []))
        return importlib.machinery.ModuleSpec(fullname, _AliasLoader(new))


if not any(type(f).__name__ == "_MovedFinder" for f in sys.meta_path):
    # before the path finders: granular_cli.engines.base must be the module of its new name,
    # not a second copy that the path finder would load below the alias of its package
    sys.meta_path.insert(0, _MovedFinder())

#: public name -> the submodule that defines it
_EXPORTS = {
    "analysis": ("AnalysisError", "AnalysisParams", "analyze", "compare_paired"),
    "interface.api": ("Interrupted", "RunFailure", "RunResult", "analyze_files", "plot_files",
            "prepare_output", "run", "run_plan", "status", "summary_table", "compare_files"),
    "ensemble.sweep": ("Plan", "load_plan", "select_points"),
    "estimates.advice": ("Advice", "advise", "advice_lines"),
    "physics.build": ("Chain", "Units", "build_chain", "draw_radii", "units"),
    "ensemble.backends": ("run_realizations",),
    "physics.initial": ("initial_state", "make_chain"),
    "ensemble.modes_pipeline": ("modes_of",),
    "observe": ("make_schedule",),
    "observe.lyapunov": ("initial_tangent",),
    "observe.gali": ("initial_vectors",),
    "ensemble.realization": ("run_realization",),
    "numerics.stepper": ("Stepper", "Tangent", "TangentSet"),
    "numerics.integrators": ("METHODS", "Method", "get_method"),
    "interface.spec": ("RunSpec", "SpecError", "load_spec", "spec_from_dict"),
    "interface.report": ("status_report", "compare_lines"),
    "ensemble.store": ("build_dataset", "write_atomic"),
}
_WHERE = {name: mod for mod, names in _EXPORTS.items() for name in names}

__all__ = ["__version__", *_WHERE]


def __getattr__(name):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
