#!/usr/bin/env bash
# The chaos study (docs/CHAOS.md), from configs/chaos/: runs, analysis, figures, the table.
#
#   scripts/reproduce_chaos.sh           # the stated scale (about 100 minutes of 2 cores): runs
#                                        # in results/chaos/; analysis files, figures and the
#                                        # table in docs/chaos/
#   scripts/reproduce_chaos.sh --quick   # the pipeline in a few minutes: N = 2000, 8
#                                        # realizations, t <= 300; all under results/chaos_quick/
#   --figures-only   no runs: analyze what exists and draw the figures
# Resumable: rerun after an interruption and it continues (finished realizations and points
# are kept).  A config that ran to the end leaves docs/chaos/analysis/CONFIG.complete; with it
# committed, a later checkout skips the config (delete the marker to run it again).
# Extra arguments go to every `granchain run` (e.g. -j 2).
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/lib_reproduce.sh
parse_study_options "$@"
set -- "${REST[@]}"
if (( quick )); then
  RES=results/chaos_quick; DOC=results/chaos_quick/figures; A=results/chaos_quick/analysis
  SET=(--set chain.N=2000 --set ensemble.realizations=8 --set integration.t_max=300
       --set 'observe.dvd.times=[1,3,10,30,100,300]')
else
  RES=results/chaos; DOC=docs/chaos; A=docs/chaos/analysis; SET=()
fi
mkdir -p "$RES" "$DOC" "$A"
start=$(date +%s)
CONFIGS=(chaos_displacement chaos_momentum chaos_sonic_vacuum gali_displacement gali_momentum
         gali_sonic_vacuum)

select_pending "${CONFIGS[@]}"
if (( runs )); then
  run_selected configs/chaos "$@"
fi

echo "== analyze"
analyze_selected configs/chaos

echo "== figures"
D="$A/chaos_displacement" M="$A/chaos_momentum" S="$A/chaos_sonic_vacuum_analysis.nc"
mapfile -t DS < <(numeric_order "$D"/*_analysis.nc)  # in numeric order
mapfile -t MS < <(numeric_order "$M"/*_analysis.nc)
plot_existing lyapunov lyapunov_displacement.png "${DS[@]}" "$S"
plot_existing lyapunov lyapunov_momentum.png "${MS[@]}"
# the DVD of one realization per regime: near linear, weakly nonlinear, highly nonlinear, F = 0
plot_existing dvd dvd_displacement.png "$D"/amplitude=0.01_*_analysis.nc "$D"/amplitude=0.6_*_analysis.nc \
  "$D"/amplitude=10_*_analysis.nc "$S"
plot_existing dvd dvd_momentum.png "${MS[@]}"
# the alignment indices beside Lambda of the same orbits
G="$A/gali_displacement" GM="$A/gali_momentum" GS="$A/gali_sonic_vacuum_analysis.nc"
mapfile -t GD < <(numeric_order "$G"/*_analysis.nc)
mapfile -t GMS < <(numeric_order "$GM"/*_analysis.nc)
plot_existing gali gali_displacement.png "${GD[@]}" "$GS"
plot_existing gali gali_momentum.png "${GMS[@]}"

echo "== table"
cat "$A"/*.summary.txt > "$DOC/summary.txt" 2>/dev/null || true
python scripts/chaos_tables.py "$A" > "$DOC/tables.md"
echo "== done in $(( $(date +%s) - start )) s; figures and table in $DOC"
