"""granchain: energy transport in one-dimensional disordered granular chains.

Data path: spec (spec.py) -> chain realization (chain.py) -> integrator (integrators.py, over the
kernels of forces.py) + observers (observers.py) -> ensemble (ensemble.py) -> netCDF store
(store.py).  The CLI (cli.py) only parses, validates and calls the functions exported here.
"""

from ._numba_cache import kernel_cache
from ._version import __version__

with kernel_cache():  # the kernels' numba cache, keyed on their sources (see _numba_cache.py)
    from . import chain, ensemble, forces, integrators, observers  # noqa: F401

from .analysis import AnalysisError, AnalysisParams, analyze
from .api import (Interrupted, RunFailure, RunResult, analyze_files, plot_files, prepare_output,
                  run, run_plan, status, summary_table)
from .sweep import Plan, load_plan
from .chain import Chain, Units, build_chain, draw_radii, units
from .ensemble import Stepper, make_chain, make_schedule, run_realization, run_realizations
from .integrators import METHODS, Method, get_method
from .spec import RunSpec, SpecError, load_spec, spec_from_dict
from .store import build_dataset, write_atomic

__all__ = [
    "__version__", "run", "run_plan", "status", "load_plan", "Plan", "Interrupted", "RunFailure",
    "analyze", "analyze_files", "plot_files", "summary_table",
    "AnalysisParams", "AnalysisError", "RunResult", "prepare_output", "load_spec", "spec_from_dict",
    "RunSpec", "SpecError", "Chain", "Units", "units", "build_chain", "draw_radii",
    "make_chain", "make_schedule", "run_realization", "run_realizations", "Stepper",
    "METHODS", "Method", "get_method", "build_dataset", "write_atomic",
]
