"""The wheel holds every subpackage: pyproject's package list covers each folder of
granular_cli that has an __init__.py (a wheel without granular_cli.observe fails at the first
`granchain run`; scripts/check_wheel.sh builds and runs one, in CI)."""

from __future__ import annotations

import fnmatch
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _packages_on_disk() -> set[str]:
    return {".".join(p.parent.relative_to(ROOT).parts)
            for p in (ROOT / "granular_cli").rglob("__init__.py")}


def _shipped(name: str, setuptools: dict) -> bool:
    packages = setuptools.get("packages", [])
    if isinstance(packages, list):
        return name in packages
    include = packages.get("find", {}).get("include", [])
    return any(fnmatch.fnmatchcase(name, pattern) for pattern in include)


def test_every_subpackage_goes_into_the_wheel():
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    on_disk = _packages_on_disk()
    assert {"granular_cli", "granular_cli.observe", "granular_cli.analysis",
            "granular_cli.plots"} <= on_disk
    missing = sorted(n for n in on_disk if not _shipped(n, setuptools))
    assert not missing, f"not in the wheel: {missing}"


def test_ci_builds_and_runs_the_wheel():
    assert "scripts/check_wheel.sh" in (ROOT / ".ci" / "run").read_text()
    script = (ROOT / "scripts" / "check_wheel.sh").read_text()
    for step in ("pip wheel", "-m venv", "site-packages", '"$gc" run', '"$gc" analyze'):
        assert step in script, step


def test_the_earlier_module_names_are_the_same_modules(tmp_path):
    """Every module that moved into a layer imports under its earlier top-level name as the
    very same object (monkeypatching either patches both) keeping its own __spec__, a module
    of a moved package too, and python -m runs it."""
    import importlib
    import os
    import subprocess
    import sys

    import granular_cli

    assert len(granular_cli.MOVED) >= 36
    for old, new in granular_cli.MOVED.items():
        assert importlib.import_module(f"granular_cli.{old}") is \
            importlib.import_module(f"granular_cli.{new}"), old
        assert importlib.import_module(f"granular_cli.{old}").__spec__.name == \
            f"granular_cli.{new}", old
    from granular_cli.spec import RunSpec
    from granular_cli.interface.spec import RunSpec as R2
    assert RunSpec is R2
    import granular_cli.engines.base as moved
    import granular_cli.ensemble.engines.base as here
    assert moved is here
    env = dict(os.environ, PYTHONPATH=str(ROOT))  # this checkout, whatever is installed
    out = subprocess.run([sys.executable, "-m", "granular_cli.cli", "--version"],
                         capture_output=True, text=True, cwd=tmp_path, env=env)
    assert out.returncode == 0 and "granchain, version" in out.stdout
