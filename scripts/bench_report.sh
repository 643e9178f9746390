#!/usr/bin/env bash
# Benchmark of `evaluate report` as a whole process. What it measures and how to run it: usage()
# below (scripts/bench_report.sh --help prints it).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$root/scripts/lib/common.sh"
readonly TAG=bench_report

usage() {
  cat <<'EOF'
Benchmark of `evaluate report` as a whole process (issue 16's "evaluate report <= 5 s" and
"peak memory <= 50 MB"): the report of a reproduction's results, timed by /usr/bin/time (wall,
user + sys CPU, peak memory), REPEAT times, medians printed (memory: the largest). With BEFORE
set, the two binaries run alternately (before, after, before, ...) in one sitting, and their
reports are compared: report.md without its stage-time section, report.json without its
"timing" block, tables/ and runs/ (byte identity).

  [EVALUATE=build/apps/evaluate] [BEFORE=<other evaluate>] [REPEAT=5] [JOBS=2]
  [RESULTS=results] [REFERENCE=data/reference]
  scripts/bench_report.sh

Run it from a folder holding a reproduction (results/, data/, models/, configs/: the report's
default inputs, as reproduce.sh leaves them). Writes its reports into a temporary folder.
EOF
}
case "${1-}" in
  "") ;;
  -h | --help) usage; exit 0 ;;
  *) rs_usage_die "$TAG" "unknown argument '$1' (it takes none: its settings come from the environment)" ;;
esac
after=${EVALUATE:-$root/build/apps/evaluate}
before=${BEFORE:-}
repeat=${REPEAT:-5}
jobs=${JOBS:-2}
results=${RESULTS:-results}
reference=${REFERENCE:-data/reference}
rs_is_positive_int "$repeat" || rs_bad_input_die "$TAG" "REPEAT expects a positive integer, got '$repeat'"
rs_is_positive_int "$jobs" || rs_bad_input_die "$TAG" "JOBS expects a positive integer, got '$jobs'"
for exe in "$after" ${before:+"$before"}; do
  [ -x "$exe" ] || rs_bad_input_die "$TAG" "$exe: not found or not executable (EVALUATE / BEFORE)"
done
[ -d "$results" ] || rs_bad_input_die "$TAG" "RESULTS=$results: no such folder"
[ -d "$reference" ] || rs_bad_input_die "$TAG" "REFERENCE=$reference: no such folder"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# One timed report: appends "wall user+sys rss_kb" to $out/<label>.times.
run_once() {
  local label=$1 exe=$2
  rm -rf "$out/$label"
  /usr/bin/time -f "%e %U %S %M" -o "$out/time.txt" "$exe" report --results "$results" --reference "$reference" \
    --out "$out/$label" --jobs "$jobs" > /dev/null
  awk '{printf "%.3f %.3f %d\n", $1, $2 + $3, $4}' "$out/time.txt" >> "$out/$label.times"
}
median() { sort -n | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

labels=(after)
[ -n "$before" ] && labels=(before after)
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $(rs_nproc) cores; REPEAT=$repeat; JOBS=$jobs; $results"
for ((i = 0; i < repeat; i++)); do
  [ -n "$before" ] && run_once before "$before"
  run_once after "$after"
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '| binary | wall [s] (median) | user+sys [s] (median) | peak RSS [MB] (max) | walls [s] |\n'
printf '|---|---:|---:|---:|---|\n'
for label in "${labels[@]}"; do
  f=$out/$label.times
  printf '| %s | %s | %s | %.1f | %s |\n' "$label" "$(cut -d' ' -f1 "$f" | median)" "$(cut -d' ' -f2 "$f" | median)" \
    "$(echo "$(cut -d' ' -f3 "$f" | sort -n | tail -1) / 1024" | bc -l)" "$(cut -d' ' -f1 "$f" | tr '\n' ' ')"
done
status=0
if [ -n "$before" ]; then
  for label in before after; do
    sed '/^## Wall time of each stage/,$d' "$out/$label/report.md" > "$out/$label.md"
    /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); d.pop('timing', None); print(json.dumps(d, sort_keys=True))" \
      "$out/$label/report.json" > "$out/$label.json"
  done
  cmp -s "$out/before.md" "$out/after.md" || { echo "report.md differs between BEFORE and EVALUATE" >&2; status=1; }
  cmp -s "$out/before.json" "$out/after.json" || { echo "report.json differs between BEFORE and EVALUATE" >&2; status=1; }
  for d in tables runs; do
    diff -r "$out/before/$d" "$out/after/$d" > /dev/null || { echo "$d/ differs between BEFORE and EVALUATE" >&2; status=1; }
  done
  [ "$status" = 0 ] && echo "reports identical between BEFORE and EVALUATE (report.md, report.json but timing, tables/, runs/)"
fi
exit "$status"
