#!/usr/bin/env bash
# Benchmark of `mbsim generate`. What it measures and how to run it: usage() below
# (scripts/bench_mbsim.sh --help prints it).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$root/scripts/lib/common.sh"
readonly TAG=bench_mbsim

usage() {
  cat <<'EOF'
Benchmark of `mbsim generate`: Google Benchmark figures for one run (real-time factor per
core), then the whole 72-run paper dataset with --jobs $JOBS (default 2) timed by
/usr/bin/time -v (wall time, peak memory). Writes into a temporary folder; prints a summary.

  [BUILD_DIR=build] [JOBS=2] scripts/bench_mbsim.sh
EOF
}
case "${1-}" in
  "") ;;
  -h | --help) usage; exit 0 ;;
  *) rs_usage_die "$TAG" "unknown argument '$1' (it takes none: BUILD_DIR and JOBS come from the environment)" ;;
esac
build=${BUILD_DIR:-$root/build}
jobs=${JOBS:-2}
rs_is_positive_int "$jobs" || rs_bad_input_die "$TAG" "JOBS expects a positive integer, got '$jobs'"
for exe in "$build/apps/mbsim" "$build/benchmarks/bench_mbsim"; do
  [ -x "$exe" ] || rs_bad_input_die "$TAG" "$exe: not found (BUILD_DIR=$build; build first: ./scripts/test.sh or cmake --build build)"
done
"$build/benchmarks/bench_mbsim" --benchmark_counters_tabular=true
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
log=$(mktemp)
/usr/bin/time -v "$build/apps/mbsim" generate --vehicle "$root/configs/vehicle.yaml" \
  --sensors "$root/configs/sensors.yaml" --scenarios "$root/scenarios/paper.yaml" \
  --out "$out" --jobs "$jobs" --quiet 2> "$log"
wall=$(grep 'Elapsed (wall clock)' "$log" | awk '{print $NF}')
rss=$(grep 'Maximum resident set size' "$log" | awk '{print $NF}')
echo "72 runs with --jobs $jobs: wall $wall, peak memory $((rss / 1024)) MB"
rm -f "$log"
