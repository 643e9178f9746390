#!/usr/bin/env bash
# Benchmark of `mbsim generate`: Google Benchmark figures for one run (real-time factor per
# core), then the whole 72-run paper dataset with --jobs 2 timed by /usr/bin/time -v (wall time,
# peak memory). Writes into a temporary folder; prints a summary.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
jobs=${JOBS:-2}
[ -x "$build/apps/mbsim" ] || { echo "bench_mbsim: build first (./scripts/test.sh or cmake --build build)" >&2; exit 2; }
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
