#!/usr/bin/env bash
# cli_solver_fault: runs that CVODE cannot integrate fail alone: `mbsim generate` carries on with
# the other runs, lists every failed run at the end (scenario id, CVODE flag name, time reached,
# the setting or model condition behind it), writes no file or temporary for it, prints nothing
# of CVODE's own on stderr, and exits 1; a rerun skips the good files and fails the bad run again.
#
# tests/cli/data/solver_fault.yaml: two ordinary runs, a 30 cm bump that drives a wheel past the
# end of its travel (must fail, and promptly: the step collapses and the simulator stops it
# instead of taking 200000 futile steps), and an 80 cm pothole whose tyre lift-off falls on a
# breakpoint of the road input (must not fail). tests/cli/data/solver_budget.yaml: max_steps 3,
# too few for any run.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

DATA=$ROOT/tests/cli/data
BAD=bump_v10.0_h0.30_l1.00_left
GOOD=(flat_v5.0 bump_v10.0_h0.05_l1.00_both pothole_v10.0_h0.80_l1.00_right)
gen() {  # gen <scenario file> <out> [more args]
  local scenarios=$1 out=$2
  shift 2
  run_capture "$TMP/run" "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" \
    --sensors "$ROOT/configs/sensors.yaml" --scenarios "$scenarios" --out "$out" --jobs 2 --quiet "$@"
}
# No CVODE text on stderr: its messages are part of the run's error (one place, with the id).
expect_no_cvode_stderr() {
  expect_not_contains "$(cat "$TMP/run/stderr")" "CVODE" "$1: stderr"
}
failed_lines() { grep -c '^FAILED ' "$TMP/run/stdout" || true; }

# --- one run out of four fails ------------------------------------------------------------------
OUT=$TMP/out
gen "$DATA/solver_fault.yaml" "$OUT"
expect_rc 1 "$RC" "mbsim generate with one run beyond the suspension's travel" "$TMP/run"
summary=$(cat "$TMP/run/stdout")
expect_contains "$summary" "runs: 4  done: 3  skipped: 0  failed: 1" "summary"
[[ $(failed_lines) == 1 ]] || fail "summary: expected exactly one FAILED line, got:"$'\n'"$summary"
line=$(grep '^FAILED ' "$TMP/run/stdout")
expect_contains "$line" "FAILED $BAD: CVode failed with CV_" "failure line (scenario id, flag name)"
[[ $line =~ at\ t\ =\ 0\.3[0-9]*\ s ]] || fail "failure line: expected the time on the bump (at t = 0.3.. s), got: $line"
expect_contains "$line" "step size fell below the round-off of t" "failure line (why CVODE stopped)"
[[ $line == *"position problem"* || $line == *"mass matrix"* ]] ||
  fail "failure line: expected the model condition (position problem / mass matrix), got: $line"
expect_contains "$line" "CVODE: " "failure line (CVODE's own message)"
expect_no_cvode_stderr "mbsim generate"
for id in "${GOOD[@]}"; do
  [[ -f $OUT/$id.h5 ]] || fail "the good run $id has no file in $OUT: $(ls "$OUT")"
done
[[ ! -e $OUT/$BAD.h5 ]] || fail "the failed run $BAD has a file $OUT/$BAD.h5"
[[ $(count_files "$OUT" '*.tmp') == 0 ]] || fail "temporaries left after the failed run: $(ls "$OUT")"
[[ $(count_files "$OUT" '*') == 3 ]] || fail "expected exactly the 3 good files in $OUT, found: $(ls "$OUT")"
run_capture "$TMP/summary" "$MBSIM" summary "$OUT"
expect_rc 0 "$RC" "mbsim summary of the good files" "$TMP/summary"
expect_contains "$(cat "$TMP/summary/stdout")" "3 file(s), 0 unreadable or incomplete" "mbsim summary"

note "rerun: the good files are skipped, the bad run fails again"
gen "$DATA/solver_fault.yaml" "$OUT"
expect_rc 1 "$RC" "mbsim generate rerun" "$TMP/run"
expect_contains "$(cat "$TMP/run/stdout")" "runs: 4  done: 0  skipped: 3  failed: 1" "rerun summary"
expect_contains "$(cat "$TMP/run/stdout")" "FAILED $BAD: " "rerun summary"
expect_no_cvode_stderr "mbsim generate rerun"

note "--only the bad run"
gen "$DATA/solver_fault.yaml" "$TMP/only" --only "$BAD"
expect_rc 1 "$RC" "mbsim generate --only $BAD" "$TMP/run"
expect_contains "$(cat "$TMP/run/stdout")" "runs: 1  done: 0  skipped: 0  failed: 1" "--only summary"
[[ $(count_files "$TMP/only" '*') == 0 ]] || fail "--only $BAD: expected an empty folder, found: $(ls "$TMP/only")"

# --- absurd settings: every run fails, each is listed, in scenario order -----------------------
gen "$DATA/solver_budget.yaml" "$TMP/budget"
expect_rc 1 "$RC" "mbsim generate with max_steps 3" "$TMP/run"
summary=$(cat "$TMP/run/stdout")
expect_contains "$summary" "runs: 2  done: 0  skipped: 0  failed: 2" "max_steps 3 summary"
[[ $(failed_lines) == 2 ]] || fail "max_steps 3: expected two FAILED lines, got:"$'\n'"$summary"
mapfile -t lines < <(grep '^FAILED ' "$TMP/run/stdout")
expect_contains "${lines[0]}" "FAILED flat_v5.0: CVode failed with CV_TOO_MUCH_WORK at t = " "first failure line"
expect_contains "${lines[1]}" "FAILED bump_v10.0_h0.05_l1.00_both: CVode failed with CV_TOO_MUCH_WORK at t = " \
  "second failure line (scenario-file order)"
for l in "${lines[@]}"; do
  expect_contains "$l" "simulation.max_steps = 3" "failure line (the setting behind it)"
done
expect_no_cvode_stderr "mbsim generate with max_steps 3"
[[ $(count_files "$TMP/budget" '*') == 0 ]] || fail "max_steps 3: expected no file, found: $(ls "$TMP/budget")"

echo "cli_solver_fault: ok"
