#!/usr/bin/env bash
# cli_ekf_interrupt: `ekf-run` killed with SIGKILL part-way leaves no estimate file that a reader
# would take for complete unless it is whole (every <out>/<estimator>/<id>.h5 present after the
# kill equals, byte for byte, the file of an uninterrupted run; the rest are *.h5.tmp); a rerun
# reuses exactly the files complete at the kill (untouched), writes the rest and leaves no *.tmp,
# and its files equal the uninterrupted run's byte for byte. An estimate file cut short at its
# final path (not something ekf-run writes, but a disk can) is not reused but written again.
#
# Inputs made here: 16 reference runs of 1.5 s (tests/cli/data/ekf_runs.yaml), a reduced model
# (`fitmodel fit`) and a tuning (`tuneq --no-optimise`, calibrated on all 16 runs: on the
# symmetric runs alone Q has no roll variance and every filter stops at its first update).
# fitmodel, tuneq and ekf-run are taken from the folder of the mbsim binary.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

BIN=$(dirname "$MBSIM")
for tool in fitmodel tuneq ekf-run; do
  [[ -x $BIN/$tool ]] || fail "$BIN/$tool is not built (expected beside mbsim)"
done
readonly RUNS=16 ESTIMATORS=2
readonly TOTAL=$((RUNS * ESTIMATORS))

REF=$TMP/ref
run_capture "$TMP/gen" "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" \
  --sensors "$ROOT/configs/sensors.yaml" --scenarios "$ROOT/tests/cli/data/ekf_runs.yaml" \
  --out "$REF" --jobs 2 --quiet
expect_rc 0 "$RC" "mbsim generate (inputs)" "$TMP/gen"
run_capture "$TMP/fit" "$BIN/fitmodel" fit --vehicle "$ROOT/configs/vehicle.yaml" -o "$TMP/reduced.yaml" --samples ""
expect_rc 0 "$RC" "fitmodel fit" "$TMP/fit"
run_capture "$TMP/tune" "$BIN/tuneq" --model "$TMP/reduced.yaml" --sensors "$ROOT/configs/sensors.yaml" \
  --data "$REF" -o "$TMP/tuning.yaml" --calibration-every 1 --no-optimise --jobs 2
expect_rc 0 "$RC" "tuneq" "$TMP/tune"

EKF_ARGS=("$REF" --model "$TMP/reduced.yaml" --tuning "$TMP/tuning.yaml"
  --paper "$ROOT/configs/paper_tables.yaml" --quiet)
estimates() { find "$1" -name '*.h5' | sort; }

note "uninterrupted run"
CLEAN=$TMP/clean
run_capture "$TMP/clean_run" "$BIN/ekf-run" "${EKF_ARGS[@]}" -o "$CLEAN" --jobs 1
expect_rc 0 "$RC" "ekf-run (uninterrupted)" "$TMP/clean_run"
n=$(estimates "$CLEAN" | wc -l)
((n == TOTAL)) || fail "uninterrupted ekf-run: expected $TOTAL estimate files, found $n"

# Kill once at least 2 estimate files are complete (a *.h5 exists only after its rename) and,
# for at most ~0.5 s more, preferably while one is being written (a *.h5.tmp exists).
OUT=$TMP/out
killed_with=-1
for attempt in 1 2 3; do
  rm -rf "$OUT"
  "$BIN/ekf-run" "${EKF_ARGS[@]}" -o "$OUT" --jobs 1 >"$TMP/bg.log" 2>&1 &
  pid=$!
  for ((i = 0; i < 6000; ++i)); do
    (($(count_files "$OUT/imu" '*.h5') + $(count_files "$OUT/imu+deflection" '*.h5') >= 2)) && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
  done
  t_end=$((SECONDS + 1))
  while ((SECONDS < t_end)) && kill -0 "$pid" 2>/dev/null; do
    (($(count_files "$OUT/imu" '*.tmp') + $(count_files "$OUT/imu+deflection" '*.tmp') > 0)) && break
  done
  kill -KILL "$pid" 2>/dev/null || true
  status=0
  { wait "$pid"; } 2>/dev/null || status=$?
  n=$(estimates "$OUT" | wc -l)
  tmp=$(find "$OUT" -name '*.tmp' | wc -l)
  note "attempt $attempt: exit status $status after SIGKILL, $n of $TOTAL estimate files, $tmp *.tmp"
  if ((status != 137)); then
    ((status == 0)) || fail "ekf-run ended on its own with status $status before the kill:"$'\n'"$(cat "$TMP/bg.log")"
  fi
  if ((n > 0 && n < TOTAL)); then
    killed_with=$n
    break
  fi
  ((n == 0)) && fail "attempt $attempt: no complete estimate file before the kill (status $status):"$'\n'"$(cat "$TMP/bg.log")"
done
((killed_with > 0)) || fail "could not kill ekf-run part-way in 3 attempts (always all $TOTAL written)"

# Only estimator folders, complete files and temporaries.
while IFS= read -r f; do
  rel=${f#"$OUT"/}
  case $rel in
    imu | imu+deflection) ;;
    imu/*.h5 | imu+deflection/*.h5 | imu/*.h5.tmp | imu+deflection/*.h5.tmp) ;;
    *) fail "after SIGKILL: unexpected entry $rel in $OUT (expected <estimator>/*.h5 and *.h5.tmp)" ;;
  esac
done < <(find "$OUT" -mindepth 1)
# Every file a reader could take for complete is whole: the same bytes as the uninterrupted run's.
declare -A inode_of
while IFS= read -r f; do
  rel=${f#"$OUT"/}
  cmp -s "$f" "$CLEAN/$rel" || fail "after SIGKILL: $rel is not the complete file (differs from the uninterrupted run's)"
  inode_of[$f]=$(stat -c '%i' "$f")
done < <(estimates "$OUT")

note "rerun to completion"
run_capture "$TMP/rerun" "$BIN/ekf-run" "${EKF_ARGS[@]}" -o "$OUT" --jobs 2
expect_rc 0 "$RC" "ekf-run rerun after SIGKILL" "$TMP/rerun"
expect_contains "$(cat "$TMP/rerun/stdout")" "$TOTAL estimator runs (0 failed, $killed_with reused from existing files)" \
  "rerun summary (the files complete at the kill are reused)"
for f in "${!inode_of[@]}"; do
  [[ ${inode_of[$f]} == "$(stat -c '%i' "$f")" ]] || fail "rerun: ${f#"$OUT"/} was complete before the kill but was rewritten"
done
n=$(estimates "$OUT" | wc -l)
((n == TOTAL)) || fail "after the rerun: expected $TOTAL estimate files, found $n"
leftover=$(find "$OUT" -name '*.tmp')
[[ -z $leftover ]] || fail "after the rerun: temporaries left: $leftover"
while IFS= read -r f; do
  rel=${f#"$CLEAN"/}
  cmp "$f" "$OUT/$rel" >/dev/null || fail "after the rerun: $rel differs from the uninterrupted run's"
done < <(estimates "$CLEAN")
# The tables printed by the rerun (from reused and new files) equal the uninterrupted run's.
diff <(grep '^|' "$TMP/clean_run/stdout") <(grep '^|' "$TMP/rerun/stdout") >"$TMP/tables.diff" ||
  fail "rerun: the RMSE tables differ from the uninterrupted run's:"$'\n'"$(head -20 "$TMP/tables.diff")"

note "an estimate file cut short at its final path is written again, not reused"
victim=$(estimates "$OUT" | head -1)
truncate -s $(($(stat -c %s "$victim") / 2)) "$victim"
run_capture "$TMP/rerun2" "$BIN/ekf-run" "${EKF_ARGS[@]}" -o "$OUT" --jobs 2
expect_rc 0 "$RC" "ekf-run after truncating ${victim#"$OUT"/}" "$TMP/rerun2"
expect_contains "$(cat "$TMP/rerun2/stdout")" "(0 failed, $((TOTAL - 1)) reused from existing files)" \
  "ekf-run after truncating one file (that one is filtered again)"
cmp "$victim" "$CLEAN/${victim#"$OUT"/}" >/dev/null || fail "the rewritten ${victim#"$OUT"/} differs from the uninterrupted run's"

echo "cli_ekf_interrupt: ok ($killed_with of $TOTAL estimate files complete at the kill)"
