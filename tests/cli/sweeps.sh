#!/usr/bin/env bash
# cli_sweeps: the sweep scripts (docs/sweeps.md) write the expected job lists; a sweep run by GNU
# parallel records every job in its joblog, a rerun skips the finished jobs, a SIGKILLed sweep
# resumes without redoing the jobs that finished before the kill, a failing job does not stop
# the others and is listed at the end (exit 1), and --retry-failed runs only the failed ones.
# The jobs run a stand-in `ekf-run` (a script recording its arguments), so the test checks the
# driver, not the filter, and takes a few seconds.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

command -v parallel >/dev/null || { echo "SKIP: GNU parallel is not installed" >&2; exit "$SKIP_CODE"; }

# --- job lists -------------------------------------------------------------------------------
cd "$ROOT"
list=$("$ROOT/scripts/sweep_noise.sh" --list --results "$TMP/r" --bin /opt/rs/bin --data /d/ref --models /m)
expected="/opt/rs/bin/ekf-run /d/ref --model /m/reduced.yaml --tuning /m/tuning.yaml --estimator imu --imu-noise-scale 0.5 --out $TMP/r/noise/imu-0.5 --states-only --jobs 1 --quiet
/opt/rs/bin/ekf-run /d/ref --model /m/reduced.yaml --tuning /m/tuning.yaml --estimator imu+deflection --imu-noise-scale 0.5 --out $TMP/r/noise/imu-0.5 --states-only --jobs 1 --quiet
/opt/rs/bin/ekf-run /d/ref --model /m/reduced.yaml --tuning /m/tuning.yaml --estimator imu --imu-noise-scale 0.25 --out $TMP/r/noise/imu-0.25 --states-only --jobs 1 --quiet
/opt/rs/bin/ekf-run /d/ref --model /m/reduced.yaml --tuning /m/tuning.yaml --estimator imu+deflection --imu-noise-scale 0.25 --out $TMP/r/noise/imu-0.25 --states-only --jobs 1 --quiet
/opt/rs/bin/ekf-run /d/ref --model /m/reduced.yaml --tuning /m/tuning.yaml --estimator imu+deflection --deflection-noise-scale 0.5 --out $TMP/r/noise/deflection-0.5 --states-only --jobs 1 --quiet
/opt/rs/bin/ekf-run /d/ref --model /m/reduced.yaml --tuning /m/tuning.yaml --estimator imu+deflection --deflection-noise-scale 0.25 --out $TMP/r/noise/deflection-0.25 --states-only --jobs 1 --quiet"
[[ "$list" == "$expected" ]] || fail "noise job list differs:
$list"

list=$("$ROOT/scripts/sweep_tuning.sh" --list --results "$TMP/r")
[[ $(grep -c . <<<"$list") == 12 ]] || fail "tuning sweep: expected 12 jobs, got $(grep -c . <<<"$list")"
grep -q -- "--contact-rate-variance 1e-3 --out $TMP/r/tuning/contact_rate_variance-1e-3 " <<<"$list" || fail "no sigma^2(zr_dot) = 1e-3 job"
grep -q -- "--zr-variance 1e-5 --out $TMP/r/tuning/zr_variance-1e-5 " <<<"$list" || fail "no zr dummy 1e-5 job"
[[ $(grep -c -- "--estimator imu " <<<"$list") == 12 ]] || fail "tuning sweep should use estimator 1 by default"
list=$("$ROOT/scripts/sweep_tuning.sh" --list --results "$TMP/r" --estimator both)
[[ $(grep -c -- "--estimator both " <<<"$list") == 12 ]] || fail "--estimator both not passed on"

list=$("$ROOT/scripts/sweep_perturbation.sh" --list --results "$TMP/r" --models /m --sets 3)
[[ $(grep -c . <<<"$list") == 3 ]] || fail "perturbation sweep --sets 3: expected 3 jobs"
grep -q "fitmodel fit --vehicle /m/perturbed/vehicle_p2.yaml --out /m/perturbed/reduced_p2.yaml --samples \"\" && build/apps/ekf-run data/reference --model /m/perturbed/reduced_p2.yaml --tuning /m/tuning.yaml --allow-model-mismatch --out $TMP/r/perturbation/p2 " <<<"$list" \
  || fail "perturbation job 2 is not 'fit then ekf-run with the re-fitted model':
$list"

# --tuning: another tuning file (the paper-faithful variant's) in every job
list=$("$ROOT/scripts/sweep_noise.sh" --list --results "$TMP/r/paper_estimator" --models /m --tuning /t/tuning_paper.yaml)
[[ $(grep -c -- "--tuning /t/tuning_paper.yaml --estimator" <<<"$list") == 6 ]] || fail "noise sweep: --tuning not in every job:
$list"
grep -q -- "--out $TMP/r/paper_estimator/noise/imu-0.5 " <<<"$list" || fail "noise sweep: --results not honoured with --tuning"
list=$("$ROOT/scripts/sweep_perturbation.sh" --list --results "$TMP/r" --models /m --tuning /t/p.yaml --sets 25)
[[ $(grep -c -- "--tuning /t/p.yaml --allow-model-mismatch" <<<"$list") == 25 ]] || fail "perturbation sweep: --tuning not in its 25 jobs"
grep -q -- "--out $TMP/r/perturbation/p25 " <<<"$list" || fail "perturbation sweep --sets 25: no p25 job"
[[ $("$ROOT/scripts/sweep_tuning.sh" --list --results "$TMP/r" --tuning /t/x.yaml | grep -c -- "--tuning /t/x.yaml ") == 12 ]] \
  || fail "tuning sweep: --tuning not passed on"

# bad options: one line, non-zero
if out=$("$ROOT/scripts/sweep_noise.sh" --jobs 0 2>&1); then fail "--jobs 0 accepted"; fi
[[ $out == *"--jobs expects a positive integer"* ]] || fail "unexpected message for --jobs 0: $out"
if out=$("$ROOT/scripts/sweep_tuning.sh" --estimator gps --list 2>&1); then fail "--estimator gps accepted"; fi
if out=$("$ROOT/scripts/sweep_noise.sh" --results "$TMP/r" --bin "$TMP/nowhere" 2>&1); then fail "missing ekf-run accepted"; fi
[[ $out == *"$TMP/nowhere/ekf-run: missing"* ]] || fail "missing binary not named: $out"

# --- running, resuming, failures -----------------------------------------------------------
BIN=$TMP/bin
mkdir -p "$BIN" "$TMP/models" "$TMP/data"
touch "$TMP/models/reduced.yaml" "$TMP/models/tuning.yaml"
RECORD=$TMP/record.txt
: >"$RECORD"
cat >"$BIN/ekf-run" <<'SH'
#!/usr/bin/env bash
# stand-in for ekf-run: records its --out and estimator, sleeps, fails where told to
out="" est=""
while (($#)); do
  case "$1" in --out) out="$2"; shift ;; --estimator) est="$2"; shift ;; esac
  shift
done
sleep "${FAKE_SLEEP:-0}"
if [[ -n "${FAKE_FAIL:-}" && "$out" == *"$FAKE_FAIL" ]]; then echo "fake failure" >&2; exit 3; fi
echo "$out $est" >>"$FAKE_RECORD"
SH
chmod +x "$BIN/ekf-run"
export FAKE_RECORD=$RECORD
sweep() { "$ROOT/scripts/sweep_noise.sh" --results "$TMP/r" --bin "$BIN" --data "$TMP/data" --models "$TMP/models" "$@"; }

sweep --jobs 2 2>"$TMP/log1" || fail "first sweep failed: $(cat "$TMP/log1")"
[[ $(wc -l <"$RECORD") == 6 ]] || fail "expected 6 jobs run, got $(wc -l <"$RECORD")"
sweep --jobs 2 2>"$TMP/log2" || fail "resumed sweep failed"
[[ $(wc -l <"$RECORD") == 6 ]] || fail "a rerun redid finished jobs ($(wc -l <"$RECORD") records)"
grep -q "6 jobs (6 already finished)" "$TMP/log2" || fail "rerun did not report the finished jobs: $(cat "$TMP/log2")"

# SIGKILL part-way: jobs of 1 s, one at a time; kill after the second has finished.
rm -rf "$TMP/r/sweeps" && : >"$RECORD"
FAKE_SLEEP=1 setsid "$ROOT/scripts/sweep_noise.sh" --results "$TMP/r" --bin "$BIN" --data "$TMP/data" \
  --models "$TMP/models" --jobs 1 2>/dev/null &
pid=$!
for _ in $(seq 1 200); do
  (($(wc -l <"$RECORD") >= 2)) && break
  sleep 0.05
done
kill -KILL -- "-$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
killed_at=$(wc -l <"$RECORD")
((killed_at >= 2 && killed_at < 6)) || fail "the kill came at $killed_at of 6 jobs; expected part-way"
# The jobs the joblog records as finished at the kill must not run again. (A job that finished
# its work but was killed before parallel logged it is redone: that is allowed.)
logged=$(awk -F'\t' 'NR > 1 && $7 == 0 { print $9 }' "$TMP/r/sweeps/noise/joblog")
[[ -n "$logged" ]] || fail "no job was logged as finished before the kill"
sweep --jobs 2 2>"$TMP/log3" || fail "resume after SIGKILL failed: $(cat "$TMP/log3")"
while IFS= read -r cmd; do
  est=$(grep -o -- '--estimator [^ ]*' <<<"$cmd" | cut -d' ' -f2)
  out=$(grep -o -- '--out [^ ]*' <<<"$cmd" | cut -d' ' -f2)
  n=$(grep -c -x -F -- "$out $est" "$RECORD" || true)
  [[ $n == 1 ]] || fail "job '$out $est' was finished at the kill but ran $n times"
done <<<"$logged"
[[ $(sort -u "$RECORD" | wc -l) == 6 ]] || fail "not every job ran after the resume"

# A failing job: the others finish, the failed one is listed, exit 1; --retry-failed runs only it.
rm -rf "$TMP/r/sweeps" && : >"$RECORD"
if FAKE_FAIL=deflection-0.25 sweep --jobs 2 2>"$TMP/log4"; then fail "a sweep with a failed job exited 0"; fi
grep -q "failed jobs" "$TMP/log4" || fail "failed jobs not listed: $(cat "$TMP/log4")"
grep -q "deflection-0.25" "$TMP/log4" || fail "the failed job is not named: $(cat "$TMP/log4")"
[[ $(wc -l <"$RECORD") == 5 ]] || fail "the other 5 jobs should have finished, got $(wc -l <"$RECORD")"
sweep --jobs 2 --retry-failed 2>"$TMP/log5" || fail "retry failed: $(cat "$TMP/log5")"
[[ $(wc -l <"$RECORD") == 6 ]] || fail "--retry-failed should run exactly the failed job"
grep -q "noise/deflection-0.25 imu+deflection" "$RECORD" || fail "the retried job did not run"
echo "PASS: $TEST_NAME"
