#!/usr/bin/env bash
# cli_interrupt: `mbsim generate` killed with SIGKILL part-way leaves only complete *.h5 files
# (partial output stays in *.h5.tmp); a rerun skips the files written before the kill, leaves
# them untouched, and completes the rest; the files, both those complete at the kill and those
# written by the rerun (the runs in progress at the kill among them), equal those of an
# uninterrupted run in every dataset and attribute except the wall time (/solver@wall_time_s).
#
# Instead of scenarios/paper.yaml (72 runs of 5 s) this uses a 24-run matrix of 2 s runs written
# here, so the test takes a few seconds. The kill comes when at least 2 files are complete (polled),
# which is "some but not all" on any machine speed, preferably while a *.h5.tmp is being written;
# if the run finished before the kill anyway, the runs are made longer and the test retries.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
source "$(dirname "${BASH_SOURCE[0]}")/h5_compare.sh"

readonly TOTAL=24
OUT=$TMP/out
SCN=$TMP/interrupt.yaml
write_scenarios() {
  cat >"$SCN" <<YAML
# 2 x 2 x 2 x 1 x 3 = 24 runs (docs/configs.md, scenario file)
format: ridesense-scenarios
version: 1
defaults: {obstacle_time_s: 0.3, duration_s: $1}
matrix:
  shape: [bump, pothole]
  speed_mps: [5.0, 10.0]
  height_m: [0.05, 0.10]
  length_m: [1.00]
  side: [both, left, right]
YAML
}
GEN_ARGS=(--vehicle "$ROOT/configs/vehicle.yaml" --sensors "$ROOT/configs/sensors.yaml"
  --scenarios "$SCN" --out "$OUT" --jobs 2 --quiet)

duration=2.0
killed_with=-1
for attempt in 1 2 3 4; do
  rm -rf "$OUT"
  write_scenarios "$duration"
  "$MBSIM" generate "${GEN_ARGS[@]}" >"$TMP/bg.log" 2>&1 &
  pid=$!
  # Poll for complete files (a *.h5 exists only after its rename), at most 60 s.
  for ((i = 0; i < 3000; ++i)); do
    (($(count_files "$OUT" '*.h5') >= 2)) && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.02
  done
  # Then, for at most ~1 s, wait for a file being written (*.h5.tmp) so that the kill is likely
  # to land in the middle of an HDF5 write, the case the tmp + rename scheme is for.
  t_end=$((SECONDS + 1))
  while ((SECONDS <= t_end)) && kill -0 "$pid" 2>/dev/null; do
    (($(count_files "$OUT" '*.tmp') > 0)) && break
  done
  kill -KILL "$pid" 2>/dev/null || true
  status=0
  { wait "$pid"; } 2>/dev/null || status=$?
  n=$(count_files "$OUT" '*.h5')
  note "attempt $attempt (runs of $duration s): exit status $status after SIGKILL, $n of $TOTAL *.h5," \
    "$(count_files "$OUT" '*.tmp') *.tmp"
  if ((status != 137)); then
    # The process ended on its own before the kill.
    ((status == 0)) || fail "mbsim generate ended on its own with status $status before the kill:"$'\n'"$(cat "$TMP/bg.log")"
  fi
  if ((n > 0 && n < TOTAL)); then
    killed_with=$n
    break
  fi
  ((n == 0)) && fail "attempt $attempt: no complete file before the kill (status $status):"$'\n'"$(cat "$TMP/bg.log")"
  duration=$(awk -v d="$duration" 'BEGIN { printf "%.1f", 2 * d }')  # all written: longer runs
done
((killed_with > 0)) || fail "could not kill mbsim generate part-way in 4 attempts (always all $TOTAL written)"

# Only complete files and temporaries: every entry is <id>.h5 or <id>.h5.tmp.
for f in "$OUT"/* "$OUT"/.[!.]*; do
  [[ -e $f ]] || continue
  case $f in
    *.h5 | *.h5.tmp) ;;
    *) fail "after SIGKILL: unexpected entry $f in $OUT (expected only *.h5 and *.h5.tmp)" ;;
  esac
done

run_capture "$TMP/summary" "$MBSIM" summary "$OUT"
expect_rc 0 "$RC" "mbsim summary after SIGKILL (every *.h5 must be complete)" "$TMP/summary"
expect_contains "$(cat "$TMP/summary/stdout")" "$killed_with file(s), 0 unreadable or incomplete" \
  "mbsim summary after SIGKILL"

check_h5_status_complete "$OUT" "interrupt: after SIGKILL"

declare -A inode_of
for f in "$OUT"/*.h5; do inode_of[$f]=$(stat -c '%i' "$f"); done

# Scenario ids complete at the kill, and those whose file was being written (a *.h5.tmp:
# <id>.<pid>.<n>.h5.tmp, or <id>.h5.tmp from writers before per-writer names).
complete_at_kill=()
for f in "$OUT"/*.h5; do complete_at_kill+=("$(basename "$f" .h5)"); done
in_progress_at_kill=()
for f in "$OUT"/*.h5.tmp; do
  [[ -e $f ]] || continue
  base=$(basename "$f" .h5.tmp)
  [[ $base =~ ^(.*)\.[0-9]+\.[0-9]+$ ]] && base=${BASH_REMATCH[1]}
  in_progress_at_kill+=("$base")
done

note "rerun to completion"
run_capture "$TMP/rerun" "$MBSIM" generate "${GEN_ARGS[@]}"
expect_rc 0 "$RC" "mbsim generate rerun after SIGKILL" "$TMP/rerun"
summary=$(cat "$TMP/rerun/stdout")
expect_contains "$summary" "runs: $TOTAL " "rerun summary"
expect_contains "$summary" "skipped: $killed_with " "rerun summary (files complete before the kill)"
expect_contains "$summary" "done: $((TOTAL - killed_with)) " "rerun summary (the rest)"
expect_contains "$summary" "failed: 0" "rerun summary"
for f in "${!inode_of[@]}"; do
  [[ ${inode_of[$f]} == "$(stat -c '%i' "$f")" ]] || fail "rerun: $f was complete before the kill but was rewritten"
done

n=$(count_files "$OUT" '*.h5')
[[ $n == "$TOTAL" ]] || fail "after the rerun: expected $TOTAL *.h5, found $n"
tmp=$(count_files "$OUT" '*.tmp')
# Every run of the rerun wrote <id>.h5.tmp and renamed it, replacing the leftovers of the kill.
[[ $tmp == 0 ]] || fail "after the rerun: expected no *.tmp left, found $tmp: $(ls "$OUT"/*.tmp)"
run_capture "$TMP/summary" "$MBSIM" summary "$OUT"
expect_rc 0 "$RC" "mbsim summary after the rerun" "$TMP/summary"
expect_contains "$(cat "$TMP/summary/stdout")" "$TOTAL file(s), 0 unreadable or incomplete" "mbsim summary after the rerun"

# The same files as an uninterrupted run: a sample of ids (to keep the test short) of up to 2
# files complete at the kill and up to 3 written by the rerun, those in progress at the kill first.
sample=("${complete_at_kill[@]:0:2}")
rest=("${in_progress_at_kill[@]}")
for f in "$OUT"/*.h5; do
  id=$(basename "$f" .h5)
  [[ " ${complete_at_kill[*]} " == *" $id "* || " ${rest[*]} " == *" $id "* ]] || rest+=("$id")
done
sample+=("${rest[@]:0:3}")
CLEAN=$TMP/clean
clean_args=(--vehicle "$ROOT/configs/vehicle.yaml" --sensors "$ROOT/configs/sensors.yaml"
  --scenarios "$SCN" --out "$CLEAN" --jobs 2 --quiet)
for id in "${sample[@]}"; do clean_args+=(--only "$id"); done
note "uninterrupted run of ${sample[*]}"
run_capture "$TMP/clean_run" "$MBSIM" generate "${clean_args[@]}"
expect_rc 0 "$RC" "mbsim generate (uninterrupted run of the sample)" "$TMP/clean_run"
for id in "${sample[@]}"; do
  [[ -f $CLEAN/$id.h5 ]] || fail "uninterrupted run: $CLEAN/$id.h5 was not written"
  same_reference_file "$OUT/$id.h5" "$CLEAN/$id.h5" "$id (killed run + rerun vs uninterrupted run)"
done

echo "cli_interrupt: ok ($killed_with of $TOTAL complete at the kill, ${#in_progress_at_kill[@]} in progress;" \
  "${#sample[@]} files equal to an uninterrupted run's)"
