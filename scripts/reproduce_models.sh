#!/usr/bin/env bash
# The trade between models (docs/MODELS.md), from configs/models/: Hertz, fput4, fput3 and
# harmonic on the same chains after a displacement and a momentum excitation, u = 0.01 ... 10;
# runs, analysis, figures, the paired tables (scripts/models_tables.py) and the wall times.
#
#   scripts/reproduce_models.sh            # the stated scale (N = 2e4, t_max = 1e4, 100
#                                          # realizations: hours of 2 cores); runs in
#                                          # results/models/, analyses, figures and tables in
#                                          # docs/models/
#   scripts/reproduce_models.sh --quick    # the whole study in minutes: N = 3000, t_max = 1000,
#                                          # 16 realizations; all under results/models_quick/
#   --figures-only   no runs: analyze what exists, draw the figures, make the tables
#   --only PATTERN   only the configs whose name matches (e.g. --only displacement_)
# Resumable: rerun after an interruption and it continues (finished realizations and points
# are kept).  A config that ran to the end leaves ANALYSIS/CONFIG.complete; with it committed,
# a later checkout skips the config (delete the marker to run it again).  The paired tables
# need the run files (results/...), which are not committed: a checkout with the markers but
# without the runs keeps the committed tables.  Extra arguments go to every `granchain run`.
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/lib_reproduce.sh
only=""
parse_study_options "$@"
set -- "${REST[@]}"
if (( quick )); then
  RES=results/models_quick; DOC=results/models_quick/figures; A=results/models_quick/analysis
  SET=(--set chain.N=3000 --set ensemble.realizations=16 --set integration.t_max=1000)
else
  RES=results/models; DOC=docs/models; A=docs/models/analysis; SET=()
fi
mkdir -p "$RES" "$DOC" "$A"
start=$(date +%s)
CONFIGS=()
for kind in displacement momentum; do
  for model in hertz fput4 fput3 harmonic; do CONFIGS+=("${kind}_${model}"); done
done

wanted=()
for c in "${CONFIGS[@]}"; do [[ -z "$only" || "$c" == *$only* ]] && wanted+=("$c"); done
select_pending "${wanted[@]}"
# a run whose realizations blew up (fput4 and fput3 run away at large amplitudes: docs/
# STABILITY.md) writes its file with them flagged and exits 3: that is a result here, not a
# failure of the study
granchain() {
  local rc=0
  if [[ "$1" == analyze ]]; then  # a point whose every realization blew up has nothing to
    set -- $(python - "$@" <<'PY'   # analyze: it is left out (the tables count it as such)
import sys
import netCDF4, numpy as np
keep = []
for a in sys.argv[1:]:
    if a.endswith(".nc") and not a.endswith("_analysis.nc"):
        try:
            with netCDF4.Dataset(a) as nc:
                nc.set_auto_mask(False)  # NaN (not blown up) is the variable's fill value
                if np.all(np.isfinite(nc["blow_up_time"][:])):
                    print(f"== {a}: every realization blew up, not analyzed", file=sys.stderr)
                    continue
        except (OSError, IndexError, KeyError):
            pass
    keep.append(a)
print(" ".join(keep))
PY
)
  fi
  command granchain "$@" || rc=$?
  if [[ "$1" == run && $rc == 3 ]]; then
    echo "== blow-ups flagged in the run file (exit 3): kept as a result" >&2
    return 0
  fi
  return $rc
}
if (( runs )); then
  # the per-point wall times ("POINT: R realizations in S s") go to the log, after a line
  # naming their config
  chosen=("${selected[@]}")
  for c in "${chosen[@]}"; do
    selected=("$c")
    echo "== $c" >> "$DOC/run_log.txt"
    run_selected configs/models "$@" 2> >(tee -a "$DOC/run_log.txt" >&2)
  done
  selected=("${chosen[@]}")
fi

echo "== analyze"
analyze_selected configs/models

echo "== figures"
for kind in displacement momentum; do
  for model in hertz fput4 fput3 harmonic; do
    mapfile -t F < <(numeric_order "$A/${kind}_${model}"/*_analysis.nc)
    plot_existing amplitude "amplitude_${kind}_${model}.png" "${F[@]}" -- --dpi 150
  done
done

echo "== tables"
if compgen -G "$RES/*/*.nc" > /dev/null; then
  python scripts/models_tables.py "$RES" --log "$DOC/run_log.txt" > "$DOC/tables.md"
else
  echo "no run files under $RES: the tables are kept as they are"
fi
echo "== done in $(( $(date +%s) - start )) s; figures and tables in $DOC"
