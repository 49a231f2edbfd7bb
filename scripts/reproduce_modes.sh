#!/usr/bin/env bash
# The mode-space study (docs/MODES.md), from configs/modes/: (a) the spectra of alpha = 2, 3, 5;
# (b) single-bead excitations chosen by their modes; (c) the approach to equipartition in short
# chains; (d) single-mode against single-site excitations of equal energy.  Spectra, runs,
# analysis, figures and the tables (scripts/modes_tables.py).
#
#   scripts/reproduce_modes.sh -j 2          # the stated scale (about 1.5 hours of 2 cores):
#                                            # runs in results/modes/; analysis files, figures
#                                            # and tables in docs/modes/
#   scripts/reproduce_modes.sh --quick -j 2  # the pipeline in a few minutes: N = 2000 spectra,
#                                            # 4 realizations, t <= 1000; all under
#                                            # results/modes_quick/
#   --figures-only   no runs: analyze what exists, draw the figures, make the tables
#   --only PATTERN   only the configs whose name matches (e.g. --only equipartition)
# Resumable: rerun after an interruption and it continues (finished realizations and points
# are kept).  A config that ran to the end leaves ANALYSIS/CONFIG.complete; with it committed,
# a later checkout skips the config (delete the marker to run it again).  Extra arguments go
# to every `granchain run` and `granchain modes` (e.g. -j 2).
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/lib_reproduce.sh
only=""
parse_study_options "$@"
set -- "${REST[@]}"
SPECTRA=(spectrum_alpha2 spectrum_alpha3 spectrum_alpha5)
RUNS=(equipartition equipartition_size equal_energy_site equal_energy_mode sites sites_centre
      equipartition_sites)
if (( quick )); then
  RES=results/modes_quick; DOC=results/modes_quick/figures; A=results/modes_quick/analysis
  QUICK_SPECTRUM=(--set chain.N=2000 --set ensemble.realizations=4)
  QUICK_RUN=(--set ensemble.realizations=4 --set integration.t_max=1000
             --set 'observe.modes.times=[10,100,1000]')
  QUICK_SITES=(--set chain.N=2000 --set ensemble.realizations=4 --set integration.t_max=300)
else
  RES=results/modes; DOC=docs/modes; A=docs/modes/analysis
  QUICK_SPECTRUM=() QUICK_RUN=() QUICK_SITES=()
fi
mkdir -p "$RES" "$DOC" "$A"
start=$(date +%s)

pick() {  # the configs of $@ that --only names
  local c
  for c in "$@"; do [[ -z "$only" || "$c" == *$only* ]] && echo "$c"; done
  return 0
}

# (a) the spectra: granchain modes, its analysis file into $A
mapfile -t wanted < <(pick "${SPECTRA[@]}")
selected=()
(( ${#wanted[@]} )) && select_pending "${wanted[@]}"
if (( runs )); then
  for c in "${selected[@]}"; do
    echo "== $c"
    s=$(date +%s)
    granchain modes "configs/modes/$c.yaml" -o "$RES/${c}_modes.nc" "${QUICK_SPECTRUM[@]}" "$@"
    echo "$c: $(( $(date +%s) - s )) s" >> "$DOC/wall_times.txt"
    cp "$RES/${c}_modes_analysis.nc" "$A/${c}_modes_analysis.nc"
    date -u +"%Y-%m-%dT%H:%M:%SZ finished and analyzed" > "$A/$c.complete"
  done
fi

# (b)-(d) the runs
mapfile -t wanted < <(pick "${RUNS[@]}")
selected=()
(( ${#wanted[@]} )) && select_pending "${wanted[@]}"
chosen=("${selected[@]}")
if (( runs )); then
  for c in "${chosen[@]}"; do
    selected=("$c")
    if [[ $c == sites* ]]; then SET=("${QUICK_SITES[@]}"); else SET=("${QUICK_RUN[@]}"); fi
    run_selected configs/modes "$@"
  done
fi
selected=("${chosen[@]}")
echo "== analyze"
analyze_selected configs/modes

echo "== figures"
plot_existing spectrum spectrum.png "$A"/spectrum_alpha{2,3,5}_modes_analysis.nc -- --dpi 150
mapfile -t EQ < <(numeric_order "$A"/equipartition/*_analysis.nc)
plot_existing equipartition equipartition.png "${EQ[@]}" -- --dpi 150
plot_existing mode_energy mode_energy_u10.png "$A"/equipartition/amplitude=10_analysis.nc \
  "$A"/equipartition/amplitude=0.1_analysis.nc -- --dpi 150
plot_existing equipartition equipartition_sites.png "$A"/equipartition_sites/*_analysis.nc \
  "$A"/equipartition/amplitude={1,10}_analysis.nc -- --dpi 150
mapfile -t NS < <(numeric_order "$A"/equipartition_size/*_analysis.nc)
plot_existing equipartition equipartition_size.png "${NS[@]}" -- --dpi 150
plot_existing equipartition equal_energy.png "$A"/equal_energy_site/*_analysis.nc \
  "$A"/equal_energy_mode/*_analysis.nc -- --dpi 150
SITES=("$A"/sites/*_analysis.nc "$A"/sites_centre/*_analysis.nc)
plot_existing m2 sites_m2.png "${SITES[@]}" -- --dpi 150
plot_existing participation sites_participation.png "${SITES[@]}" -- --dpi 150
plot_existing lyapunov sites_lyapunov.png "${SITES[@]}" -- --dpi 150

echo "== tables"
python scripts/modes_tables.py "$A" > "$DOC/tables.md"
echo "== done in $(( $(date +%s) - start )) s; figures and tables in $DOC"
