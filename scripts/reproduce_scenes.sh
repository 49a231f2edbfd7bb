#!/usr/bin/env bash
# The scenes beyond the paper (docs/SCENES.md), from configs/scenes/: runs, analysis, figures,
# the tables.  (a) The paper's disorder split in two: radii (both parts), masses, contacts;
# (b) a steel/aluminium dimer driven at its left wall, at a small and a large amplitude,
# across the frequencies, beside its bands (granchain modes); (c) dashpots against spreading.
#
#   scripts/reproduce_scenes.sh           # the stated scale (about 40 minutes of one core):
#                                         # runs in results/scenes/; analysis files, figures
#                                         # and tables in docs/scenes/
#   scripts/reproduce_scenes.sh --quick   # the pipeline in a few minutes: N = 2000, 8
#                                         # realizations, t <= 500; all under results/scenes_quick/
#   --figures-only   no runs: analyze what exists and draw the figures
#   --only split_masses,...   only these configs
# Resumable: rerun after an interruption and it continues (finished realizations and points
# are kept).  A config that ran to the end leaves docs/scenes/analysis/CONFIG.complete; with it
# committed, a later checkout skips the config (delete the marker to run it again).
# Extra arguments go to every `granchain run` (e.g. -j 2).
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/lib_reproduce.sh
only="split_radii,split_masses,split_contacts,dimer_drive_small,dimer_drive_large,dashpot,dashpot_none"
parse_study_options "$@"
set -- "${REST[@]}"
if (( quick )); then
  RES=results/scenes_quick; DOC=results/scenes_quick/figures; A=results/scenes_quick/analysis
  SET=(--set chain.N=2000 --set ensemble.realizations=8 --set integration.t_max=500)
else
  RES=results/scenes; DOC=docs/scenes; A=docs/scenes/analysis; SET=()
fi
mkdir -p "$RES" "$DOC" "$A"
start=$(date +%s)

select_pending ${only//,/ }
if (( runs )); then
  run_selected configs/scenes "$@"
fi

echo "== analyze"
analyze_selected configs/scenes
# the dimer's bands: granchain modes writes the modes file and its analysis (no run)
if [[ ! -e "$A/dimer_modes_analysis.nc" ]] && (( runs )); then
  granchain modes configs/scenes/dimer_modes.yaml -o "$RES/dimer_modes.nc" -q
  cp "$RES/dimer_modes_analysis.nc" "$A/dimer_modes_analysis.nc"
fi

echo "== figures"
for kind in displacement momentum; do
  files=()
  for c in split_radii split_masses split_contacts; do
    mapfile -t got < <(numeric_order "$A/$c"/kind="$kind"_*_analysis.nc)
    files+=("${got[@]}")
  done
  plot_existing beta "split_${kind}_beta.png" "${files[@]}"
  plot_existing amplitude "split_${kind}_amplitude.png" "${files[@]}"
done

mapfile -t SMALL < <(numeric_order "$A"/dimer_drive_small/*_analysis.nc)
mapfile -t LARGE < <(numeric_order "$A"/dimer_drive_large/*_analysis.nc)
plot_existing transmission dimer_transmission.png "${SMALL[@]}" "${LARGE[@]}" \
  "$A/dimer_modes_analysis.nc"
mapfile -t DAMPED < <(numeric_order "$A"/dashpot/*_analysis.nc)
plot_existing beta dashpot_beta.png "$A/dashpot_none_analysis.nc" "${DAMPED[@]}"
plot_existing participation dashpot_participation.png "$A/dashpot_none_analysis.nc" "${DAMPED[@]}"

echo "== tables"
cat "$A"/*.summary.txt > "$DOC/summary.txt" 2>/dev/null || true
python scripts/scenes_tables.py "$A" "$DOC/wall_times.txt" > "$DOC/tables.md"
echo "== done in $(( $(date +%s) - start )) s; figures and tables in $DOC"
