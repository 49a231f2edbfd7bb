#!/usr/bin/env bash
# The trade between models (docs/MODELS.md), from configs/models/: Hertz, fput4, fput3 and
# harmonic on the same chains after a displacement and a momentum excitation, u = 0.01 ... 10,
# one point (a kind and an amplitude) at a time: its four runs (hertz first), then its point
# file (scripts/models_point.py: every number the tables need, the wall times, the machine, the
# date and this command) and the four analysis files; last the figures and the tables
# (scripts/models_tables.py and scripts/models_figure.py, from the point files alone).
#
#   scripts/reproduce_models.sh -j 2       # the stated scale (N = 2e4, t_max = 1e4, 100
#                                          # realizations: 4.4 h of 2 cores for the
#                                          # 20 points); runs in
#                                          # results/models/, point files in docs/models/points/,
#                                          # analyses, figures and tables in docs/models/
#   scripts/reproduce_models.sh --quick    # the whole grid in minutes: N = 3000, t_max = 1000,
#                                          # 16 realizations; all under results/models_quick/
#   --points "KIND:AMP ..."  these points, in this order (e.g. "displacement:0.1 momentum:1");
#                    default: where the models depart from Hertz first, displacement then
#                    momentum at u = 0.0215, 0.0464, 0.215, 0.464, 1, 0.1, 0.01, 2.15, 4.64, 10
#   --figures-only   no runs: write the point files of the points whose four runs are there,
#                    draw the figures, make the tables
#   --only PATTERN   run only the configs whose name matches (e.g. --only displacement_); a
#                    point file needs all four runs of its point
# The options may come in any order, before or after those for `granchain run` (e.g. -j 2).
# Progress survives point by point: a point whose file exists (committed: docs/models/points/)
# is skipped (delete the file to run it again), so a later checkout on a fresh machine goes on
# with the points not yet done, and the tables hold every point done so far.  A point stopped
# midway resumes from its checkpoints on the same machine (results/ is not committed).  Extra
# arguments go to every `granchain run` (without -q: its "wrote ... in S s" line is the wall
# time of the point file).
set -euo pipefail
cd "$(dirname "$0")/.."
COMMAND=scripts/reproduce_models.sh  # as given, for the point files
for a in "$@"; do if [[ "$a" == *[[:space:]]* ]]; then COMMAND+=" '$a'"; else COMMAND+=" $a"; fi; done

source scripts/lib_reproduce.sh
only="" points="" rest=()
while (( $# )); do  # --points anywhere before a `--`; the study's other options as the others'
  case "$1" in
    --points) points=$(option_value --points "list of KIND:AMPLITUDE" "${2-}") || exit 2
              shift ;;
    --) rest+=("$@"); break ;;
    *) rest+=("$1") ;;
  esac
  shift
done
parse_study_options "${rest[@]}"
set -- "${REST[@]}"
if (( quick )); then
  RES=results/models_quick; DOC=results/models_quick/figures; A=results/models_quick/analysis
  PTS=results/models_quick/points
  SET=(--set chain.N=3000 --set ensemble.realizations=16 --set integration.t_max=1000)
else
  RES=results/models; DOC=docs/models; A=docs/models/analysis; PTS=docs/models/points; SET=()
fi
mkdir -p "$RES" "$DOC" "$A" "$PTS"
start=$(date +%s)
MODELS=(hertz fput4 fput3 harmonic)
plan=$(python scripts/models_point.py plan ${points:+--points "$points"})  # KIND AMP NAME

# a run whose realizations blew up (fput4 and fput3 run away at large amplitudes: docs/
# STABILITY.md) writes its file with them flagged and exits 3: that is a result here, not a
# failure of the study
run_model() {
  local rc=0
  granchain run "$@" || rc=$?
  if (( rc == 3 )); then
    echo "== blow-ups flagged in the run file (exit 3): kept as a result" >&2
    return 0
  fi
  return $rc
}

done_points=0
mapfile -t PLAN <<< "$plan"
for line in "${PLAN[@]}"; do
  read -r kind amp name <<< "$line"
  pf="$PTS/${kind}_u=${amp}.json"
  if [[ -e "$pf" ]]; then
    echo "== $kind u = $amp: done ($pf; delete it to run again)"
    done_points=$(( done_points + 1 ))
    continue
  fi
  if (( runs )); then
    for model in "${MODELS[@]}"; do
      c="${kind}_${model}"
      [[ -z "$only" || "$c" == *$only* ]] || continue
      echo "== $c, $name"
      mkdir -p "$RES/$c"
      run_model "configs/models/$c.yaml" -o "$RES/$c" --point "$name" "${SET[@]}" "$@" |
        tee -a "$RES/$c/$name.log"
    done
  fi
  have=0
  for model in "${MODELS[@]}"; do [[ -e "$RES/${kind}_$model/$name.nc" ]] && have=$(( have + 1 )); done
  if (( have == ${#MODELS[@]} )); then
    python scripts/models_point.py write "$RES" "$kind" "$amp" --analysis "$A" -o "$PTS" \
      --command "$COMMAND"
    done_points=$(( done_points + 1 ))
  else
    echo "== $kind u = $amp: $have of ${#MODELS[@]} runs complete, no point file yet"
  fi
done

echo "== figures"
for kind in displacement momentum; do
  for model in "${MODELS[@]}"; do
    mapfile -t F < <(numeric_order "$A/${kind}_${model}"/*_analysis.nc)
    plot_existing amplitude "amplitude_${kind}_${model}.png" "${F[@]}" -- --dpi 150
  done
done

echo "== tables"
python scripts/models_tables.py "$PTS" > "$DOC/tables.md"
python scripts/models_figure.py "$PTS" -o "$DOC/models_against_hertz.png"
echo "== done in $(( $(date +%s) - start )) s: $done_points point(s) of this list done; point" \
     "files in $PTS, figures and tables in $DOC"
