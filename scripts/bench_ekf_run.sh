#!/usr/bin/env bash
# Benchmark of ekf-run as a whole process (I/O included). What it measures and how to run it:
# usage() below (scripts/bench_ekf_run.sh --help prints it).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$root/scripts/lib/common.sh"
readonly TAG=bench_ekf_run

usage() {
  cat <<'EOF'
Benchmark of ekf-run as a whole process, I/O included: one process estimating one reference
run with both estimators, timed by /usr/bin/time (user + sys CPU, wall, peak memory), REPEAT
times per case, medians printed. Cases: "full" (the default estimate files), "states" (--states-only,
the sweeps' files) and "rts" (--smoother rts). With BEFORE set, the two binaries run
alternately (before, after, before, ...) in one sitting, and the estimate files of the last
repetition of each case are compared with cmp (byte identity).

  [EKF_RUN=build/apps/ekf-run] [BEFORE=<other ekf-run>] [REPEAT=7]
  [REFERENCE=data/reference/bump_v10.0_h0.05_l1.00_both.h5] [MODELS=models]
  scripts/bench_ekf_run.sh

Run it from a folder holding data/, models/ and configs/ (a reproduction; configs/ is taken
from the repository if missing). The real-time factor per core is the filtered time (both
estimators: 2 x the run's duration) over user + sys. Writes into a temporary folder.
EOF
}
case "${1-}" in
  "") ;;
  -h | --help) usage; exit 0 ;;
  *) rs_usage_die "$TAG" "unknown argument '$1' (it takes none: its settings come from the environment)" ;;
esac
after=${EKF_RUN:-$root/build/apps/ekf-run}
before=${BEFORE:-}
repeat=${REPEAT:-7}
reference=${REFERENCE:-data/reference/bump_v10.0_h0.05_l1.00_both.h5}
models=${MODELS:-models}
rs_is_positive_int "$repeat" || rs_bad_input_die "$TAG" "REPEAT expects a positive integer, got '$repeat'"
for exe in "$after" ${before:+"$before"}; do
  [ -x "$exe" ] || rs_bad_input_die "$TAG" "$exe: not found or not executable (EKF_RUN / BEFORE)"
done
[ -f "$reference" ] || rs_bad_input_die "$TAG" "REFERENCE=$reference: no such file"
for f in "$models/reduced.yaml" "$models/tuning.yaml"; do
  [ -f "$f" ] || rs_bad_input_die "$TAG" "MODELS=$models: $f missing"
done
paper=configs/paper_tables.yaml
[ -f "$paper" ] || paper=$root/configs/paper_tables.yaml
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
duration=$(/usr/bin/python3 -c "import h5py,sys; t=h5py.File(sys.argv[1])['/truth/time'][:,0]; print(t[-1]-t[0])" "$reference" 2>/dev/null || echo 5)

# One timed run: appends "user+sys wall rss_kb" to $out/<label>.<case>.times.
run_once() {
  local label=$1 exe=$2 case=$3 extra=()
  case $case in
    states) extra=(--states-only) ;;
    rts) extra=(--smoother rts) ;;
  esac
  rm -rf "$out/$label.$case"
  /usr/bin/time -f "%U %S %e %M" -o "$out/time.txt" "$exe" "$reference" --model "$models/reduced.yaml" \
    --tuning "$models/tuning.yaml" --paper "$paper" --out "$out/$label.$case" --quiet --force \
    "${extra[@]}" > /dev/null
  awk '{printf "%.3f %.3f %d\n", $1 + $2, $3, $4}' "$out/time.txt" >> "$out/$label.$case.times"
}
median() { sort -n | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

labels=(after)
[ -n "$before" ] && labels=(before after)
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $(rs_nproc) cores; REPEAT=$repeat; $reference"
for case in full states rts; do
  for ((i = 0; i < repeat; i++)); do
    run_once after "$after" "$case"
    [ -n "$before" ] && run_once before "$before" "$case"
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '| case | binary | user+sys [s] (median) | wall [s] (median) | peak RSS [MB] (max) | real time per core |\n'
printf '|---|---|---:|---:|---:|---:|\n'
status=0
for case in full states rts; do
  for label in "${labels[@]}"; do
    f=$out/$label.$case.times
    cpu=$(cut -d' ' -f1 "$f" | median)
    wall=$(cut -d' ' -f2 "$f" | median)
    rss=$(cut -d' ' -f3 "$f" | sort -n | tail -1)
    printf '| %s | %s | %s | %s | %.1f | %.0fx |\n' "$case" "$label" "$cpu" "$wall" "$(echo "$rss / 1024" | bc -l)" \
      "$(echo "2 * $duration / $cpu" | bc -l)"
  done
  if [ -n "$before" ]; then
    for f in "$out/before.$case"/*/*.h5; do
      g=$out/after.$case/${f#"$out/before.$case/"}
      if ! cmp -s "$f" "$g"; then
        echo "$case: ${f#"$out/before.$case/"} differs between BEFORE and EKF_RUN" >&2
        status=1
      fi
    done
  fi
done
[ -n "$before" ] && [ "$status" = 0 ] && echo "estimate files byte-identical between BEFORE and EKF_RUN (all cases)"
exit "$status"
