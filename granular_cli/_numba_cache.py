"""Where numba caches granchain's compiled kernels.

numba's ``cache=True`` keys each function's cache on its own source file only: after an edit
(or a ``git pull``) of forces.py, integrators.py would load its stale compiled copy of the old
kernels.  granchain therefore caches its kernels in a folder named by a hash of all kernel
sources and the numba version, so any change to any of them compiles afresh.  The folder is
``$GRANCHAIN_CACHE_DIR`` or ``$XDG_CACHE_HOME/granchain/numba`` (default ``~/.cache``); numba's
global setting is restored after granchain's modules are loaded.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from pathlib import Path

#: the modules that define numba kernels (the one list: the package loads each of them inside
#: kernel_cache(), and the cache folder is named by a hash of their sources)
KERNEL_MODULES = ("numerics.forces", "numerics.integrators", "numerics.measures")
#: hashed with them (tests/test_laws.py: every module a kernel module imports from): they
#: define no kernel (they import without numba), but what numba compiles in: physics/chain.py
#: the ChainArrays the kernels take, physics/boundaries.py the driven wall's motion,
#: numerics/methods.py the stage codes (DRIFT, KICK, CORRECTOR) the stage loop branches on,
#: and the contact laws (physics/laws/: every module there), plain functions with their codes
_COMPILED_IN = ("physics.chain", "physics.boundaries", "numerics.methods")
_COMPILED_IN_FOLDERS = ("physics/laws",)


def kernel_sources() -> list[Path]:
    """The files whose text the compiled kernels depend on, in a fixed order."""
    here = Path(__file__).parent
    files = [here.joinpath(*name.split(".")).with_suffix(".py")
             for name in KERNEL_MODULES + _COMPILED_IN]
    for folder in _COMPILED_IN_FOLDERS:
        files += sorted((here / folder).glob("*.py"))
    return files


def kernel_source_hash() -> str:
    import numba

    h = hashlib.sha256(numba.__version__.encode())
    for path in kernel_sources():
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    env = os.environ.get("GRANCHAIN_CACHE_DIR")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "granchain" / "numba"


def cache_is_cold() -> bool:
    """True if no kernel of this granchain install (its sources, their folder and the numba
    version) is cached yet: the first run compiles them (~20 s)."""
    try:
        from .numerics import forces

        folder = Path(forces.kick._cache._cache_path)  # numba's cache folder of the kernels
    except (ImportError, AttributeError):  # another numba layout: any cached kernel counts
        folder = cache_root() / kernel_source_hash()
    try:
        return not any(folder.rglob("*.nbi"))
    except OSError:
        return True


@contextlib.contextmanager
def kernel_cache():
    """Within this context, numba functions defined with cache=True cache under the hash dir."""
    from numba.core import config

    old = config.CACHE_DIR
    try:
        d = cache_root() / kernel_source_hash()
        d.mkdir(parents=True, exist_ok=True)
        config.CACHE_DIR = str(d)
    except OSError:  # unwritable home: fall back to numba's default (beside the sources)
        d = None
    try:
        yield d
    finally:
        config.CACHE_DIR = old
