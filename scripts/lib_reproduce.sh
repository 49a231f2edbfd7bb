# Shared by reproduce_open.sh, reproduce_chaos.sh and reproduce_models.sh (sourced, not run): the
# options they share, the configs still to run, running and analyzing them.  The caller sets RES
# (run outputs), A (analysis files), DOC (wall_times.txt), SET (extra --set arguments).
shopt -s nullglob  # an empty glob is no file, here and in the caller's figure lists

# option_value OPTION WHAT VALUE: VALUE, or a one-line error (status 2) where it is missing or
# is another option
option_value() {
  if [[ -z "$3" || "$3" == --* ]]; then
    echo "error: $1 needs a $2 (got ${3:-nothing})" >&2
    return 2
  fi
  printf '%s' "$3"
}

# parse_study_options ARGS...: --quick, --figures-only and --only VALUE, anywhere among the
# arguments (sets quick, runs and only; only keeps the caller's default when not given); the
# other arguments, in their order, are left in REST (for every `granchain run`), and so is
# everything after a `--`
parse_study_options() {
  quick=0 runs=1 REST=()
  while (( $# )); do
    case "$1" in
      --quick) quick=1 ;;
      --figures-only) runs=0 ;;
      --only) only=$(option_value --only PATTERN "${2-}") || exit 2; shift ;;
      --) shift; REST+=("$@"); break ;;
      *) REST+=("$1") ;;
    esac
    shift
  done
  no_run_arguments --figures-only
}

# no_run_arguments OPTION: with nothing to run (runs=0), arguments for `granchain run` in REST
# are a mistake (a misspelled study option, say): a one-line error, exit 2
no_run_arguments() {
  if (( ! runs && ${#REST[@]} )); then
    echo "error: $1 runs nothing, so these arguments have no use: ${REST[*]} (the study's" \
         "options: --quick, --figures-only, --only PATTERN and the script's own)" >&2
    exit 2
  fi
}

# select_pending CONFIG...: the configs without their $A/CONFIG.complete marker go to `selected`
selected=()
select_pending() {
  local c
  for c in "$@"; do
    if [[ -e "$A/$c.complete" ]]; then
      echo "== $c: complete ($A/$c.complete; delete it to run again)"
    else
      selected+=("$c")
    fi
  done
}

# numeric_order FILES...: the files, one a line, ordered by the number after the first '=' of
# their names (a sweep point's first parameter: amplitude=0.0215_... before amplitude=0.1_...)
numeric_order() {
  local f b
  for f in "$@"; do b=$(basename "$f"); b=${b#*=}; printf '%s\t%s\n' "${b%%_*}" "$f"; done |
    sort -g -k1,1 | cut -f2-
}

# plot_existing KIND OUT FILES... [-- PLOT ARGS...]: draw into $DOC/OUT those of the files that
# are there (nothing analyzed yet: say so and skip)
plot_existing() {
  local kind=$1 out=$2 f have=() extra=()
  shift 2
  while (( $# )); do
    if [[ "$1" == -- ]]; then shift; extra=("$@"); break; fi
    [[ -e "$1" ]] && have+=("$1")
    shift
  done
  if (( ! ${#have[@]} )); then echo "skip $out (nothing analyzed yet)"; return 0; fi
  granchain plot "${have[@]}" -k "$kind" -o "$DOC/$out" "${extra[@]}"
}

# out_of DIR CONFIG: the output of DIR/CONFIG.yaml under $RES (a folder for a sweep)
out_of() {
  if grep -q '^sweep:' "$1/$2.yaml"; then echo "$RES/$2"; else echo "$RES/$2.nc"; fi
}

# analyze_one DIR CONFIG: the analysis files of DIR/CONFIG.yaml into $A (a sweep's points,
# finished or in progress, in numeric order (numeric_order); a run, finished or from its checkpoint), with its
# summary in $A/CONFIG.summary.txt; nothing when nothing of it has run yet.  Fails when
# `granchain analyze` does.
analyze_one() {
  local dir=$1 c=$2 o parts name points
  o=$(out_of "$dir" "$c")
  if [[ -d "$o" ]]; then
    points=("$o"/*.nc)
    for parts in "$o"/.*.nc.parts; do
      name=$(basename "$parts"); name=${name#.}; name=${name%.parts}
      [[ -e "$o/$name" ]] || points+=("$o/$name")
    done
    (( ${#points[@]} )) || return 0
    mapfile -t points < <(numeric_order "${points[@]}")
    granchain analyze "${points[@]}" -o "$A/$c" | tee "$A/$c.summary.txt"
  elif [[ -e "$o" || -d "$(dirname "$o")/.$(basename "$o").parts" ]]; then
    granchain analyze "$o" -o "$A/${c}_analysis.nc" | tee "$A/$c.summary.txt"
  fi
}

# run_selected DIR [granchain run arguments...]: run every selected config of DIR in turn and
# append its wall time to $DOC/wall_times.txt; a config that ran to the end is analyzed at once
# and, if its analysis succeeded, gets its $A/CONFIG.complete marker (so a stop or a cron rerun
# later keeps it); either way it goes to `finished`
finished=()
run_selected() {
  local dir=$1 c s
  shift
  for c in "${selected[@]}"; do
    echo "== $c"
    s=$(date +%s)
    granchain run "$dir/$c.yaml" -o "$(out_of "$dir" "$c")" "${SET[@]}" "$@"
    echo "$c: $(( $(date +%s) - s )) s" >> "$DOC/wall_times.txt"
    if analyze_one "$dir" "$c"; then
      date -u +"%Y-%m-%dT%H:%M:%SZ finished and analyzed" > "$A/$c.complete"
    else
      echo "== $c: ran to the end, but its analysis failed: no marker" >&2
    fi
    finished+=("$c")
  done
}

# analyze_selected DIR: analyze every selected config of DIR that did not run to the end in
# this invocation (in progress, or runs were skipped with --figures-only)
analyze_selected() {
  local dir=$1 c f
  for c in "${selected[@]}"; do
    for f in "${finished[@]}"; do [[ "$f" == "$c" ]] && continue 2; done
    analyze_one "$dir" "$c" || echo "== $c: analysis failed" >&2
  done
}
