#!/usr/bin/env bash
# The questions the paper left open (docs/OPEN.md), from configs/open/.
#
#   scripts/reproduce_open.sh            # the stated scale (many hours on 2 cores): runs in
#                                        # results/open/; analysis files, figures, tables in
#                                        # docs/open/
#   scripts/reproduce_open.sh --quick    # the pipeline in minutes: N = 3000, 8 realizations,
#                                        # t <= 500; everything under results/open_quick/
#   --only q1,q3     only these questions (q1 q2 q3 q4)
#   --figures-only   no runs: analyze what exists (complete runs, and runs in progress from
#                    their checkpoints) and draw every figure whose runs are there
# Resumable: rerun after an interruption, or from cron, and it continues (finished
# realizations and points are kept; a second copy running on the same output exits 4).
# Across machines: a config whose run finished is analyzed at once and leaves
# docs/open/analysis/CONFIG.complete next to its analysis files (commit them after each);
# with those committed, a later checkout skips the config and draws from the committed
# analysis (delete the marker to run it again).
# Extra arguments are passed to every `granchain run` (e.g. -j 2).
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/lib_reproduce.sh
only="q1,q2,q3,q4"
parse_study_options "$@"
set -- "${REST[@]}"
if (( quick )); then
  RES=results/open_quick; DOC=results/open_quick/figures; A=results/open_quick/analysis
  SET=(--set chain.N=3000 --set ensemble.realizations=8 --set integration.t_max=500)
else
  RES=results/open; DOC=docs/open; A=docs/open/analysis; SET=()
fi
mkdir -p "$RES" "$DOC" "$A"
start=$(date +%s)

declare -A CONFIGS=(
  [q1]="q1_u02_long"
  [q2]="q2_u10_3e4 q2_u10_1e5"
  [q3]="q3_gaps_displacement q3_gaps_momentum"
  [q4]="q4_map_displacement_low q4_map_displacement_mid_a q4_map_displacement_mid_b
        q4_map_displacement_high_a q4_map_displacement_high_b q4_map_displacement_high_c
        q4_map_momentum_low q4_map_momentum_mid_a q4_map_momentum_mid_b
        q4_map_momentum_high_a q4_map_momentum_high_b q4_map_momentum_high_c
        q4_map_displacement_cross q4_map_momentum_cross
        q4_map_displacement_fine q4_map_momentum_fine"
)
for q in ${only//,/ }; do
  [[ -n "${CONFIGS[$q]:-}" ]] || { echo "reproduce_open: unknown question '$q' (allowed: q1 q2 q3 q4)" >&2; exit 2; }
  select_pending ${CONFIGS[$q]}
done

if (( runs )); then
  run_selected configs/open "$@"
fi

echo "== analyze"
analyze_selected configs/open

echo "== figures"
plot() {  # plot KIND OUT FILES...: draw those of the files that are there, if the first is
  local kind=$1 out=$2; shift 2
  if [[ ! -e "${1:-}" ]]; then echo "skip $out (nothing analyzed yet)"; return 0; fi
  local have=()
  for f in "$@"; do [[ -e "$f" ]] && have+=("$f"); done
  granchain plot "${have[@]}" -k "$kind" -o "$DOC/$out"
}
P=docs/paper/analysis  # the paper-scale points at t = 1e4, for comparison
plot beta q1_beta.png "$A/q1_u02_long_analysis.nc" "$P/fig5_weakly_nonlinear/amplitude=0.2_analysis.nc"
plot beta q2_beta.png "$A/q2_u10_3e4_analysis.nc" "$A/q2_u10_1e5_analysis.nc" \
  "$P/fig4_displacement/amplitude=10_dt=0.025_analysis.nc"
plot amplitude q3_gaps.png "$A"/q3_gaps_displacement/*_analysis.nc "$A"/q3_gaps_momentum/*_analysis.nc
plot amplitude q4_map.png "$A"/q4_map_displacement_*/*_analysis.nc "$A"/q4_map_momentum_*/*_analysis.nc

echo "== tables"
cat "$A"/*.summary.txt > "$DOC/summary.txt" 2>/dev/null || true
python scripts/open_tables.py "$A" "$DOC/wall_times.txt" > "$DOC/tables.md"
echo "== done in $(( $(date +%s) - start )) s; figures and tables in $DOC"
