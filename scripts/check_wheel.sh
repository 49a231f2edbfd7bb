#!/usr/bin/env bash
# Build granchain's wheel, install it into a fresh virtual environment (outside the checkout,
# as `pip install granchain` would) and run a small spec, its analysis and a plot with it.
# A wheel that lacks a subpackage or a data file the package reads fails here, not at a user's
# first `granchain run`.  Usage: scripts/check_wheel.sh [WORK_FOLDER]  (default: a temporary one)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
work="${1:-$(mktemp -d)}"
mkdir -p "$work"
python -m pip wheel --no-deps --quiet -w "$work/dist" "$repo"
python -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet "$work"/dist/granchain-*.whl
cd "$work"   # away from the checkout: the installed package, not the sources, is imported
"$work/venv/bin/python" - <<'PY'
import pathlib, granular_cli
where = pathlib.Path(granular_cli.__file__).resolve()
assert "site-packages" in where.parts, f"granular_cli imported from {where}, not the wheel"
PY
cat > small.yaml <<'YAML'
model: hertz
chain: {N: 200, alpha: 2.0, precompression: true}
excitation: {kind: displacement, amplitude: 1.0}
ensemble: {realizations: 4, seed: 1}
integration: {method: SABA2C, dt: 0.1, t_max: 100}
output: {path: small.nc, points_per_decade: 10}
observe:
  profiles: {times: [50, 100]}
YAML
gc="$work/venv/bin/granchain"
"$gc" --version
"$gc" run small.yaml -j 1 -q
"$gc" analyze small.nc -o small_analysis.nc
"$gc" plot small_analysis.nc --kind beta -o beta.png
test -s beta.png
echo "wheel check: $(basename "$work"/dist/granchain-*.whl) installed and ran in $work"
