#!/usr/bin/env bash
# cli_concurrent_generate: two `mbsim generate` processes on the same output folder at once
# (scenarios/smoke.yaml, then again with --force so that both rewrite every file together): both
# succeed, every *.h5 is complete and readable at every moment (polled with `mbsim summary` while
# they run), and no temporary file is left (docs/hdf5.md, "Temporary file names").
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

OUT=$TMP/out
IDS=(bump_v10.0_h0.05_l1.00_both pothole_v7.5_h0.10_l1.00_left flat_v5.0)
GEN_ARGS=(--vehicle "$ROOT/configs/vehicle.yaml" --sensors "$ROOT/configs/sensors.yaml"
  --scenarios "$ROOT/scenarios/smoke.yaml" --out "$OUT" --jobs 2 --quiet)

# concurrent_round <name> [extra flags]: starts two generators at once, polls the folder while
# they run, then checks both results.
concurrent_round() {
  local name=$1
  shift
  local dir=$TMP/$name
  mkdir -p "$dir/a" "$dir/b" "$dir/poll"
  "$MBSIM" generate "${GEN_ARGS[@]}" "$@" >"$dir/a/stdout" 2>"$dir/a/stderr" &
  local pid_a=$!
  "$MBSIM" generate "${GEN_ARGS[@]}" "$@" >"$dir/b/stdout" 2>"$dir/b/stderr" &
  local pid_b=$!
  # Every *.h5 that exists must be complete at every moment: a reader never sees a partial file.
  local polls=0
  while kill -0 "$pid_a" 2>/dev/null || kill -0 "$pid_b" 2>/dev/null; do
    if [[ -d $OUT ]]; then
      run_capture "$dir/poll" "$MBSIM" summary "$OUT"
      polls=$((polls + 1))
      if [[ $RC != 0 ]]; then
        kill "$pid_a" "$pid_b" 2>/dev/null || true
        fail "$name: while both generators ran, mbsim summary found an incomplete or unreadable *.h5 (exit $RC):"$'\n'"$(cat "$dir/poll/stdout")"$'\n'"folder: $(ls -A "$OUT")"
      fi
    fi
    sleep 0.05
  done
  local status_a=0 status_b=0
  wait "$pid_a" || status_a=$?
  wait "$pid_b" || status_b=$?
  expect_rc 0 "$status_a" "$name: first mbsim generate" "$dir/a"
  expect_rc 0 "$status_b" "$name: second mbsim generate" "$dir/b"
  local which summary n_done n_skipped
  for which in a b; do
    summary=$(cat "$dir/$which/stdout")
    expect_contains "$summary" "runs: 3 " "$name: summary of generator $which"
    expect_contains "$summary" "failed: 0" "$name: summary of generator $which"
    n_done=$(sed -n -E 's/.* done: ([0-9]+) .*/\1/p' <<<"$summary" | head -1)
    n_skipped=$(sed -n -E 's/.* skipped: ([0-9]+) .*/\1/p' <<<"$summary" | head -1)
    [[ -n $n_done && -n $n_skipped && $((n_done + n_skipped)) == 3 ]] ||
      fail "$name: generator $which: expected done + skipped = 3, got: $summary"
  done
  note "$name: both generators exit 0; $polls polls of the folder while they ran, all complete"
  check_folder "$name"
}

check_folder() {
  local h5 tmp id
  h5=$(count_files "$OUT" '*.h5')
  tmp=$(count_files "$OUT" '*.tmp*')
  [[ $h5 == 3 ]] || fail "$1: expected 3 *.h5 in $OUT, found $h5: $(ls -A "$OUT")"
  [[ $tmp == 0 ]] || fail "$1: expected no temporary file left in $OUT, found $tmp: $(ls -A "$OUT")"
  for id in "${IDS[@]}"; do
    [[ -f $OUT/$id.h5 ]] || fail "$1: expected $OUT/$id.h5, got: $(ls -A "$OUT")"
  done
  local entry
  for entry in "$OUT"/* "$OUT"/.[!.]*; do
    [[ -e $entry && $entry != *.h5 ]] && fail "$1: unexpected entry $entry in $OUT: $(ls -A "$OUT")"
  done
  run_capture "$TMP/summary" "$MBSIM" summary "$OUT"
  expect_rc 0 "$RC" "$1: mbsim summary $OUT" "$TMP/summary"
  expect_contains "$(cat "$TMP/summary/stdout")" "3 file(s), 0 unreadable or incomplete" "$1: mbsim summary"
}

note "round 1: empty folder"
concurrent_round fresh
note "round 2: --force, both rewrite every file at once"
concurrent_round force --force

# A third, sequential run finds everything complete and up to date.
run_capture "$TMP/rerun" "$MBSIM" generate "${GEN_ARGS[@]}"
expect_rc 0 "$RC" "sequential rerun" "$TMP/rerun"
expect_contains "$(cat "$TMP/rerun/stdout")" "skipped: 3" "sequential rerun summary"
check_folder "rerun"

check_h5_status_complete "$OUT" "concurrent_generate"

echo "cli_concurrent_generate: ok"
