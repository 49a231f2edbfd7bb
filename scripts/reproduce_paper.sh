#!/usr/bin/env bash
# Reproduce every figure (2-11) of Achilleos, Theocharis & Skokos from configs/paper/.
#
#   scripts/reproduce_paper.sh           # paper scale: results/paper/, figures in docs/paper/
#   scripts/reproduce_paper.sh --quick   # N = 4000, 16 realizations, t <= 2000 (< 10 minutes):
#                                        # results/paper_quick/, figures in docs/paper_quick/
#
# Resumable: rerun after an interruption and it continues (finished realizations and points are
# kept, see docs/USER_GUIDE.md, "Sweeps from cron"); run it in the background with nohup for the
# full scale.
#   --figures-only   no runs: analyze what exists (complete points, and points in progress from
#                    their checkpoints) and draw every figure whose points are there
#   --from-committed no runs, no analysis: the figures and tables from the committed analysis
#                    files in docs/paper/analysis (after a change of a plot or of the tables)
# Extra arguments are passed to every `granchain run` (e.g. -j 2); the options above may come
# anywhere among them, and everything after a `--` goes to `granchain run`.
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0 runs=1 committed=0 rest=()
while (( $# )); do  # the options anywhere before a `--`; the others go to `granchain run`
  case "$1" in
    --quick) quick=1 ;;
    --figures-only) runs=0 ;;
    --from-committed) runs=0 committed=1 ;;
    --) shift; rest+=("$@"); break ;;
    *) rest+=("$1") ;;
  esac
  shift
done
set -- "${rest[@]}"
if (( ! runs && $# )); then  # nothing runs: these were meant as something else (a typo?)
  echo "error: --figures-only and --from-committed run nothing, so these arguments have no" \
       "use: $* (the options: --quick, --figures-only, --from-committed)" >&2
  exit 2
fi
if (( quick )); then
  RES=results/paper_quick; FIG=docs/paper_quick
  SET=(--set chain.N=4000 --set ensemble.realizations=16 --set integration.t_max=2000
       --set "observe.profiles.times=[500, 1000, 2000]"
       --set "observe.velocities={times: [100, 200, 400, 800, 1600], realizations: [0]}")
else
  RES=results/paper; FIG=docs/paper; SET=()
fi
mkdir -p "$RES" "$FIG"
start=$(date +%s)

configs=(fig2_harmonic_displacement fig2_harmonic_momentum fig3_spacetime fig4_displacement
         fig4_sonic_vacuum fig5_weakly_nonlinear fig9_sonic_vacuum fig9_momentum)
if (( runs )); then
  for c in "${configs[@]}"; do
    echo "== $c"
    granchain run "configs/paper/$c.yaml" -o "$RES/$c" "${SET[@]}" "$@"
  done
fi

shopt -s nullglob
if (( committed )); then
  A=docs/paper/analysis
  for c in "${configs[@]}"; do  # the summary lines, as analyze prints them
    python -c 'import sys, xarray as xr; from granular_cli.api import summary_table
print(summary_table([xr.load_dataset(f) for f in sys.argv[1:]]))' "$A/$c"/*_analysis.nc
  done > "$FIG/summary.txt"
  configs=()  # nothing to analyze
else
  echo "== analyze"
  A="$RES/analysis"
  : > "$FIG/summary.txt"
fi
for c in "${configs[@]}"; do
  points=("$RES/$c"/*.nc)
  for parts in "$RES/$c"/.*.nc.parts; do  # points still in progress: their checkpoints
    name=$(basename "$parts"); name=${name#.}; name=${name%.parts}
    [[ -e "$RES/$c/$name" ]] || points+=("$RES/$c/$name")
  done
  (( ${#points[@]} )) || continue
  extra=()
  [[ $c == fig3_spacetime ]] && extra=(--bootstrap 0)  # one realization: no bootstrap band
  granchain analyze "${points[@]}" -o "$A/$c" "${extra[@]}" | tee -a "$FIG/summary.txt" || true
done
# an: CONFIG POINT... -> the analysis files of those points
an() { local c=$1; shift; for n in "$@"; do printf '%s/%s/%s_analysis.nc ' "$A" "$c" "$n"; done; }
plot() {  # plot KIND OUT FILES...: draw it if every file is there, else say what is missing
  local kind=$1 out=$2; shift 2
  for f in "$@"; do
    if [[ ! -e "$f" ]]; then echo "skip $out (no $f yet)"; return 0; fi
  done
  granchain plot "$@" -k "$kind" -o "$FIG/$out"
}

echo "== figures"
H=$(an fig2_harmonic_displacement alpha=1.1 alpha=1.5 alpha=2 alpha=3)
D=$(an fig4_displacement amplitude=0.01_dt=0.1 amplitude=0.1_dt=0.1 amplitude=1_dt=0.05 \
    amplitude=10_dt=0.025 amplitude=100_dt=0.025)
D0=$(an fig4_sonic_vacuum amplitude=1)
W=$(an fig5_weakly_nonlinear amplitude=0.2 amplitude=0.4 amplitude=0.6)
M=$(an fig9_momentum amplitude=0.01_dt=0.1 amplitude=0.1_dt=0.1 amplitude=1_dt=0.05 \
    amplitude=10_dt=0.025 amplitude=100_dt=0.02)
M0=$(an fig9_sonic_vacuum amplitude=1)
plot m2 fig2a_m2.png $H
plot beta fig2b_beta.png $H
plot participation fig2c_participation.png $H
plot pstar fig2d_pstar.png $H
plot beta fig2_momentum_beta.png $(an fig2_harmonic_momentum amplitude=1)
plot spacetime fig3_spacetime.png $(an fig3_spacetime amplitude=0.01_dt=0.1 amplitude=1_dt=0.05 \
  amplitude=10_dt=0.025)
plot profile fig3_profiles_t2000.png $(an fig3_spacetime amplitude=0.01_dt=0.1 \
  amplitude=1_dt=0.05 amplitude=10_dt=0.025)
plot m2 fig4a_m2.png $D $D0
plot beta fig4b_beta.png $D $D0
plot participation fig4c_participation.png $D $D0
plot beta fig5a_beta.png $W
plot participation fig5b_participation.png $W
plot center fig6_center_energy.png $(an fig4_displacement amplitude=0.1_dt=0.1) \
  $(an fig5_weakly_nonlinear amplitude=0.6) $(an fig4_displacement amplitude=1_dt=0.05 \
  amplitude=10_dt=0.025 amplitude=100_dt=0.025)
plot gaps fig7_gaps.png $(an fig4_displacement amplitude=10_dt=0.025 amplitude=100_dt=0.025)
plot velocity fig8_velocity.png $D0 $(an fig4_displacement amplitude=100_dt=0.025 \
  amplitude=10_dt=0.025)
plot m2 fig9a_m2.png $M $M0
plot beta fig9b_beta.png $M $M0
plot participation fig9c_participation.png $M $M0
F10=$(an fig9_momentum amplitude=0.1_dt=0.1 amplitude=0.2_dt=0.05 amplitude=0.4_dt=0.05)
plot beta fig10a_beta.png $F10
plot participation fig10b_participation.png $F10
plot profile fig11a_profiles_displacement.png $(an fig4_displacement amplitude=0.01_dt=0.1 \
  amplitude=1_dt=0.05 amplitude=10_dt=0.025) $D0
plot profile fig11b_profiles_momentum.png $(an fig9_momentum amplitude=0.01_dt=0.1 \
  amplitude=1_dt=0.05 amplitude=10_dt=0.025) $M0
echo "== tables"
# the tables of docs/REPRODUCTION.md; at paper scale also the analysis files (each < 5 MB)
# next to the figures
python scripts/paper_tables.py "$A" > "$FIG/tables.md"
if (( ! quick && ! committed )); then
  for f in "$A"/*/*_analysis.nc; do
    d="$FIG/analysis/$(basename "$(dirname "$f")")"
    mkdir -p "$d" && cp "$f" "$d/"
  done
fi
echo "== done in $(( $(date +%s) - start )) s; figures in $FIG, summary in $FIG/summary.txt," \
  "tables in $FIG/tables.md"
