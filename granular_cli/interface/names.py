"""The names the CLI, the spec and the tables share, defined once (a module without imports:
the CLI reads them for ``--help`` without loading numba, xarray or matplotlib).

The tables keyed by these names (integrators.METHODS, plots.KINDS) are built from them, so a
name here without its table entry fails at import, and an entry without a name is never used.
"""

#: contact laws (spec key ``model``; one module each in physics/laws/, which checks its list
#: against this one; docs/MODEL.md §1, §7): Hertz (Eq. 1), the linearized chain (Eq. 5) and the
#: Hertz force expanded about the precompression
FPUT_MODELS = ("fput3", "fput4")
MODEL_NAMES = ("hertz", "harmonic", *FPUT_MODELS)
#: splitting integrators (integrators.py; docs/MODEL.md §4, docs/ACCURACY.md)
METHOD_NAMES = ("SABA2C", "SABA2", "ABA2", "ABA864", "YOSHIDA4")
#: where realizations run: a local process pool, or a Dask distributed cluster
BACKENDS = ("loky", "dask")
#: figure kinds of granchain plot (plots/)
PLOT_KINDS = ("m2", "beta", "participation", "pstar", "amplitude", "center", "profile", "gaps",
              "spacetime", "velocity", "lyapunov", "dvd", "gali", "spectrum",
              "equipartition", "mode_energy", "transmission")

#: log-spaced samples per decade of t (output.points_per_decade) unless the spec says
DEFAULT_POINTS_PER_DECADE = 50

#: exit codes of the CLI (the README's table)
EXIT_OK = 0
EXIT_BUG = 1  # an unexpected failure: a traceback, please report it
EXIT_BAD_INPUT = 2
EXIT_RUN_FAILED = 3
EXIT_BUSY = 4
EXIT_INTERRUPTED = 5
EXIT_STORAGE = 6
