"""granchain: energy transport in one-dimensional disordered granular chains.

Data path: spec (spec.py) -> chain realization (chain.py, initial.py) -> integrator
(integrators.py over the kernels of forces.py, bound to a chain by stepper.py) + observables
(observe/, over the kernels of measures.py) -> one realization (realization.py) -> the ensemble
(backends.py) -> netCDF store (store.py) -> analysis (analysis/) -> plots (plots/).  The
CLI (cli.py) only parses, validates and calls the functions exported here (api.py).
The model and the numerics are described in docs/MODEL.md.

Nothing heavy is imported with the package itself: the names below are loaded on first use
(a module ``__getattr__``), so that ``granchain --help`` answers at Python start-up speed.
The numba kernel modules are always loaded inside ``kernel_cache()`` (their numba cache, keyed
on their sources, see _numba_cache.py), however they are imported.
"""

import importlib
import importlib.abc
import importlib.machinery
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

#: public name -> the submodule that defines it
_EXPORTS = {
    "analysis": ("AnalysisError", "AnalysisParams", "analyze", "compare_paired"),
    "api": ("Interrupted", "RunFailure", "RunResult", "analyze_files", "plot_files",
            "prepare_output", "run", "run_plan", "status", "summary_table"),
    "sweep": ("Plan", "load_plan", "select_points"),
    "advice": ("Advice", "advise", "advice_lines"),
    "chain": ("Chain", "Units", "build_chain", "draw_radii", "units"),
    "backends": ("run_realizations",),
    "initial": ("initial_state", "make_chain"),
    "modes_pipeline": ("modes_of",),
    "observe": ("make_schedule",),
    "observe.lyapunov": ("initial_tangent",),
    "realization": ("run_realization",),
    "stepper": ("Stepper", "Tangent"),
    "integrators": ("METHODS", "Method", "get_method"),
    "spec": ("RunSpec", "SpecError", "load_spec", "spec_from_dict"),
    "store": ("build_dataset", "write_atomic"),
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
