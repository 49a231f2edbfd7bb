#!/usr/bin/env python3
"""Check the declared dependency floors: a fresh venv with the lowest allowed versions.

    python scripts/check_floors.py            # floors of pyproject.toml (project + test extras)
    python scripts/check_floors.py --newest   # the same, with the newest versions instead

Creates a fresh virtual environment (default /tmp/granchain-floors-<mode>), pins every direct
dependency of ``[project] dependencies`` and of the ``test`` extras to its floor (``pkg>=X``
becomes the constraint ``pkg==X.*``: the floor release and its post-releases; packages pulled in
by them resolve as pip resolves them), installs the project with its test extras, prints the
versions it got, runs the quick-start of the README into the venv folder and the test suite, and
exits with the suite's status.  Takes several minutes (numba compiles afresh); run it niced in
the background:

    nohup nice -n 10 python scripts/check_floors.py > /tmp/floors.log 2>&1 &

Record its result in the development notes of docs/USER_GUIDE.md.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import platform
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REQ = re.compile(r"^\s*([A-Za-z0-9_.-]+)(\[[^\]]*\])?\s*>=\s*([0-9][0-9A-Za-z.]*)\s*$")


def requirements() -> list[str]:
    """The project's dependencies and its test extras, as written in pyproject.toml."""
    text = (ROOT / "pyproject.toml").read_text()
    try:
        import tomllib
    except ImportError:  # Python 3.10: the two lists are plain enough for a regex
        deps = re.search(r"^dependencies\s*=\s*\[(.*?)\]", text, re.S | re.M).group(1)
        test = re.search(r"^test\s*=\s*\[(.*?)\]", text, re.S | re.M).group(1)
        return re.findall(r'"([^"]+)"', deps) + re.findall(r'"([^"]+)"', test)
    data = tomllib.loads(text)["project"]
    return list(data["dependencies"]) + list(data["optional-dependencies"]["test"])


def floor_constraints(reqs: list[str]) -> list[str]:
    out = []
    for r in reqs:
        m = REQ.match(r)
        if not m:
            sys.exit(f"error: pyproject.toml: '{r}' has no plain floor 'pkg>=X'; the floor "
                     f"check pins each dependency to its floor")
        out.append(f"{m.group(1)}=={m.group(3)}.*")
    return out


def sh(cmd, **kw) -> int:
    print("$", " ".join(map(str, cmd)), flush=True)
    return subprocess.call(list(map(str, cmd)), **kw)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--newest", action="store_true", help="newest versions instead of floors")
    ap.add_argument("--venv", type=Path, default=None, help="where to create the venv")
    ap.add_argument("--python", default=sys.executable, help="interpreter for the venv")
    args = ap.parse_args()
    mode = "newest" if args.newest else "floors"
    venv = args.venv or Path(f"/tmp/granchain-{mode}")
    if venv.exists():
        shutil.rmtree(venv)
    t0 = time.time()
    print(f"granchain dependency check ({mode}) {_dt.date.today().isoformat()} on "
          f"{platform.node()}: {platform.platform()}, {os.cpu_count()} CPUs", flush=True)
    if sh([args.python, "-m", "venv", venv]):
        return 2
    py = venv / "bin" / "python"
    pip = [py, "-m", "pip", "install", "-q", "--disable-pip-version-check"]
    cons = venv / "constraints.txt"
    cons.write_text("" if args.newest else "\n".join(floor_constraints(requirements())) + "\n")
    print(cons.read_text() or "(no constraints: newest versions)", flush=True)
    if sh(pip + ["--upgrade", "pip"]) or sh(pip + ["-c", cons, f"{ROOT}[test]"]):
        print("RESULT: install failed")
        return 2
    names = [re.split(r"[\[<>=]", r)[0] for r in requirements()]
    subprocess.call([py, "-c", "import importlib.metadata as m, platform, sys; "
                     "print('python', platform.python_version()); "
                     f"[print(n, m.version(n)) for n in {names!r}]"])
    env = dict(os.environ, GRANCHAIN_CACHE_DIR=str(venv / "numba-cache"))
    env.pop("PYTHONPATH", None)
    quick = sh([venv / "bin" / "granchain", "run", "configs/quickstart.yaml", "-q",
                "-o", venv / "quickstart.nc"], cwd=ROOT, env=env)
    print(f"quick-start: exit {quick}", flush=True)
    rc = sh([py, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=ROOT, env=env)
    print(f"RESULT ({mode}): quick-start exit {quick}, pytest exit {rc}, "
          f"{(time.time() - t0) / 60:.1f} min", flush=True)
    return rc or quick


if __name__ == "__main__":
    sys.exit(main())
