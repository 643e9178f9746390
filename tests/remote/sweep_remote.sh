#!/usr/bin/env bash
# remote_sweep: the sweeps' remote mode (docs/sweeps.md, "Remote mode") on GNU parallel's
# --sshloginfile without a shared file system, with tests/remote/fake_ssh.sh standing in for ssh:
# each "host" is a folder of its own under the test's temp folder, where the jobs see only what
# parallel copied there (rsync over the stand-in). With the real ekf-run and fitmodel on a tiny
# reference (scenarios/smoke.yaml, 3 runs) it checks that
#   - the job list is the one of local mode (same jobs.txt) and names no absolute path;
#   - a remote noise sweep killed part-way (SIGKILL) left its inputs copied to the host (the
#     executable as a file, though the checkout's build/apps is a symlink), and its rerun on two
#     hosts skips the jobs the joblog had recorded as finished (--resume) and finishes the rest;
#   - the estimate files and logs come back, byte for byte the local sweep's files, and the work
#     folders are removed from the hosts at the end; a rerun with nothing left copies nothing;
#   - a perturbation sweep (a file transferred per job, two results returned per job) whose
#     results of one job fail to come back fails naming that job, which its rerun then runs (and
#     only it); its models and estimates equal the local sweep's;
#   - a noise sweep with --scores-only: evaluate is copied to the hosts, each job's score file
#     comes back without its estimates, with the runs' numbers `evaluate score` gives locally on
#     the local sweep's estimates, and a rerun runs nothing.
# The checkouts are copies of scripts/ and configs/ with build/apps a symlink to the build.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=../cli/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh" "$@"   # MBSIM, ROOT, TMP, fail, note
BIN=$(dirname "$MBSIM")
command -v parallel >/dev/null || { echo "SKIP: GNU parallel is not installed" >&2; exit "$SKIP_CODE"; }
command -v rsync >/dev/null || { echo "SKIP: rsync is not installed (scripts/install_deps.sh)" >&2; exit "$SKIP_CODE"; }
for tool in ekf-run fitmodel tuneq evaluate; do
  [[ -x $BIN/$tool ]] || fail "$BIN/$tool is not built"
done

# --- a checkout with a tiny dataset, and a copy of it for the local runs ------------------------
CO=$TMP/co LOCAL=$TMP/local HOSTS=$TMP/hosts
mkdir -p "$CO/scripts/lib" "$CO/build" "$CO/data" "$CO/models" "$HOSTS"
cp "$ROOT"/scripts/sweep_*.sh "$CO/scripts/"
cp "$ROOT"/scripts/lib/*.sh "$CO/scripts/lib/"
cp -r "$ROOT/configs" "$CO/"
ln -s "$BIN" "$CO/build/apps"
"$MBSIM" generate --vehicle "$CO/configs/vehicle.yaml" --sensors "$CO/configs/sensors.yaml" \
  --scenarios "$ROOT/scenarios/smoke.yaml" --out "$CO/data/reference" --jobs 2 --quiet >/dev/null 2>"$TMP/gen.log" \
  || fail "mbsim generate: $(cat "$TMP/gen.log")"
"$BIN/fitmodel" fit --vehicle "$CO/configs/vehicle.yaml" --out "$CO/models/reduced.yaml" --samples '' >/dev/null 2>&1 \
  || fail "fitmodel fit failed"
"$BIN/tuneq" --model "$CO/models/reduced.yaml" --sensors "$CO/configs/sensors.yaml" --data "$CO/data/reference" \
  --out "$CO/models/tuning.yaml" --calibration-every 1 --no-optimise --jobs 2 >/dev/null 2>&1 || fail "tuneq failed"
cp -a "$CO" "$LOCAL"
SSH="$ROOT/tests/remote/fake_ssh.sh $HOSTS"
printf '# one host, one job at a time\n1/hostA\n' >"$CO/one_host.txt"
printf '1/hostA\n\n1/hostB\n' >"$CO/two_hosts.txt"

# finished_seqs <joblog>: the sequence numbers of the entries with exit 0 and no signal, sorted.
finished_seqs() { awk -F'\t' 'NR > 1 && $7 == 0 && $8 == 0 { print $1 }' "$1" | sort -n; }
# entries_of <joblog> <seq>: how many entries the joblog has for job <seq>.
entries_of() { awk -F'\t' -v s="$2" 'NR > 1 && $1 == s { ++n } END { print n + 0 }' "$1"; }
# same_tree <a> <b> <what>: the same files with the same bytes (rsync's temporary dot files, which
# a SIGKILL during a return can leave, aside).
same_tree() {
  diff -r -x '.*' "$1" "$2" >"$TMP/diff.txt" 2>&1 || fail "$3: remote and local results differ:"$'\n'"$(head -20 "$TMP/diff.txt")"
}

# --- local sweeps (the reference) -----------------------------------------------------------------
(cd "$LOCAL" && scripts/sweep_noise.sh --jobs 2 2>"$TMP/local_noise.log") || fail "local noise sweep: $(cat "$TMP/local_noise.log")"
(cd "$LOCAL" && scripts/sweep_perturbation.sh --sets 2 --jobs 2 2>"$TMP/local_pert.log") \
  || fail "local perturbation sweep: $(cat "$TMP/local_pert.log")"
(($(find "$LOCAL/results/noise" -name '*.h5' | wc -l) == 18)) || fail "the local noise sweep did not write 6 x 3 estimate files"

# --- the job lists --------------------------------------------------------------------------------
cd "$CO"
remote_list=$(scripts/sweep_noise.sh --list --remote two_hosts.txt --ssh "$SSH")
[[ $remote_list == "$(cat "$LOCAL/results/sweeps/noise/jobs.txt")" ]] || fail "--remote changed the job list:"$'\n'"$remote_list"
grep -q -e "$TMP" -e ' /' -e $'\t/' results/sweeps/noise/remote.tsv && fail "remote.tsv names an absolute path:"$'\n'"$(cat results/sweeps/noise/remote.tsv)"
# tuning: 12 jobs, each returns its own --out folder
scripts/sweep_tuning.sh --list --remote two_hosts.txt >/dev/null
awk -F'\t' '{ n = split($1, w, " "); out = ""; for (i = 1; i < n; ++i) if (w[i] == "--out") out = w[i + 1]
              if (NF != 2 || $2 != out) { print "line " NR ": " $0; bad = 1 } } END { exit bad }' \
  results/sweeps/tuning/remote.tsv >"$TMP/tuning_bad.txt" || fail "tuning remote.tsv: a job does not return its --out:"$'\n'"$(cat "$TMP/tuning_bad.txt")"
[[ $(wc -l <results/sweeps/tuning/remote.tsv) == 12 ]] || fail "tuning remote.tsv: expected 12 jobs"
rm -rf results

# --- noise sweep: killed part-way on one host, resumed on two ------------------------------------
note "remote noise sweep on one host, killed after two jobs (at ${SECONDS} s)"
JOBLOG=$CO/results/sweeps/noise/joblog
setsid scripts/sweep_noise.sh --remote one_host.txt --ssh "$SSH" 2>"$TMP/killed.log" &
pid=$!
for _ in $(seq 1 1200); do
  [[ -f $JOBLOG ]] && (($(finished_seqs "$JOBLOG" | wc -l) >= 2)) && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.05
done
kill -KILL -- "-$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
done_at_kill=$(finished_seqs "$JOBLOG")
n_at_kill=$(grep -c . <<<"$done_at_kill" || true)
((n_at_kill >= 2 && n_at_kill < 6)) || fail "the kill came after $n_at_kill of 6 jobs; expected part-way:"$'\n'"$(cat "$TMP/killed.log")"
# What the job saw on the host: the inputs, copied (no shared file system), kept for the resume.
work=$(echo "$HOSTS"/hostA/ridesense-sweeps/noise-*)
[[ -d $work ]] || fail "no work folder on hostA after the kill: $(find "$HOSTS" -maxdepth 3 | head -20)"
[[ -f $work/build/apps/ekf-run && ! -L $work/build/apps && ! -L $work/build/apps/ekf-run ]] \
  || fail "ekf-run was not copied to the host as a file: $(ls -la "$work/build" "$work/build/apps" 2>&1)"
cmp -s "$work/build/apps/ekf-run" "$BIN/ekf-run" || fail "the host's ekf-run differs from the build's"
for f in data/reference/flat_v5.0.h5 models/reduced.yaml models/tuning.yaml configs/paper_tables.yaml; do
  cmp -s "$work/$f" "$CO/$f" || fail "input $f was not copied to the host"
done
[[ ! -e $HOSTS/hostA/data && ! -e $HOSTS/hostA/results ]] || fail "files outside the work folder on hostA"

note "resumed on two hosts (at ${SECONDS} s)"
scripts/sweep_noise.sh --remote two_hosts.txt --ssh "$SSH" 2>"$TMP/resume.log" || fail "the resumed sweep failed:"$'\n'"$(cat "$TMP/resume.log")"
grep -q "6 jobs ($n_at_kill already finished) on the hosts of two_hosts.txt" "$TMP/resume.log" \
  || fail "the resume did not count the $n_at_kill finished jobs:"$'\n'"$(cat "$TMP/resume.log")"
[[ $(finished_seqs "$JOBLOG" | tr '\n' ' ') == "1 2 3 4 5 6 " ]] || fail "not every job finished:"$'\n'"$(cat "$JOBLOG")"
while IFS= read -r seq; do
  [[ $(entries_of "$JOBLOG" "$seq") == 1 ]] || fail "job $seq had finished before the kill but ran again:"$'\n'"$(cat "$JOBLOG")"
done <<<"$done_at_kill"
awk -F'\t' 'NR > 1 { print $2 }' "$JOBLOG" | sort -u | tr '\n' ' ' | grep -q "hostA hostB" \
  || fail "the resumed jobs did not use both hosts:"$'\n'"$(cat "$JOBLOG")"
same_tree "$CO/results/noise" "$LOCAL/results/noise" "noise sweep"
for n in 1 2 3 4 5 6; do
  grep -q "ekf-run: 3 estimator runs (0 failed" "$CO/results/sweeps/noise/logs/$n.log" \
    || fail "log of job $n did not come back: $(cat "$CO/results/sweeps/noise/logs/$n.log" 2>&1)"
done
ls "$HOSTS"/host*/ridesense-sweeps >/dev/null 2>&1 && fail "work folders left on the hosts: $(ls -d "$HOSTS"/host*/ridesense-sweeps/*)"
# Once more: nothing left to run, so nothing is copied (no rsync to or from a host).
cat "$HOSTS"/host*.calls >"$TMP/calls_before"
scripts/sweep_noise.sh --remote two_hosts.txt --ssh "$SSH" 2>"$TMP/again.log" || fail "the rerun of a finished sweep failed:"$'\n'"$(cat "$TMP/again.log")"
grep -q "6 jobs (6 already finished)" "$TMP/again.log" || fail "the rerun did not see the finished jobs:"$'\n'"$(cat "$TMP/again.log")"
cat "$HOSTS"/host*.calls | grep -c "rsync --server" >"$TMP/n_after" || true
[[ $(cat "$TMP/n_after") == "$(grep -c "rsync --server" "$TMP/calls_before")" ]] || fail "the rerun of a finished sweep copied files"

# --- perturbation sweep: per-job transfer, two returns, one return lost ---------------------------
note "remote perturbation sweep, the estimates of job 2 lost on the way back (at ${SECONDS} s)"
JOBLOG=$CO/results/sweeps/perturbation/joblog
if FAKE_SSH_FAIL_RETURN=./p2 scripts/sweep_perturbation.sh --sets 2 --remote two_hosts.txt --ssh "$SSH" 2>"$TMP/lost.log"; then
  fail "a sweep whose results did not come back exited 0"
fi
grep -q "job 2 finished but its result results/perturbation/p2 did not come back" "$TMP/lost.log" \
  || fail "the lost result is not named:"$'\n'"$(cat "$TMP/lost.log")"
[[ $(finished_seqs "$JOBLOG" | tr '\n' ' ') == "1 " ]] || fail "the joblog should keep job 1 only:"$'\n'"$(cat "$JOBLOG")"
[[ -f models/perturbed/reduced_p2.yaml && ! -e results/perturbation/p2 ]] || fail "job 2's model should have come back, its estimates not"
scripts/sweep_perturbation.sh --sets 2 --remote two_hosts.txt --ssh "$SSH" 2>"$TMP/rerun.log" || fail "the rerun failed:"$'\n'"$(cat "$TMP/rerun.log")"
grep -q "2 jobs (1 already finished)" "$TMP/rerun.log" || fail "the rerun did not skip job 1:"$'\n'"$(cat "$TMP/rerun.log")"
[[ $(entries_of "$JOBLOG" 1) == 1 && $(entries_of "$JOBLOG" 2) == 1 ]] || fail "expected one entry per job:"$'\n'"$(cat "$JOBLOG")"
same_tree "$CO/results/perturbation" "$LOCAL/results/perturbation" "perturbation sweep"
same_tree "$CO/models/perturbed" "$LOCAL/models/perturbed" "perturbed models"
ls "$HOSTS"/host*/ridesense-sweeps >/dev/null 2>&1 && fail "work folders left on the hosts: $(ls -d "$HOSTS"/host*/ridesense-sweeps/*)"

# --- noise sweep with --scores-only ---------------------------------------------------------------
note "remote noise sweep with --scores-only (at ${SECONDS} s)"
scripts/sweep_noise.sh --scores-only --results results_sc --remote two_hosts.txt --ssh "$SSH" 2>"$TMP/sc.log" \
  || fail "the --scores-only sweep failed:"$'\n'"$(cat "$TMP/sc.log")"
[[ $(find results_sc/noise -name '*.h5' | wc -l) == 0 ]] || fail "--scores-only: estimates came back"
[[ $(find results_sc/noise -name scores.tsv | wc -l) == 6 ]] || fail "--scores-only: expected 6 score files back: $(find results_sc)"
"$BIN/evaluate" score "$LOCAL"/results/noise/*/* --reference "$LOCAL/data/reference" >/dev/null 2>"$TMP/sc_local.log" \
  || fail "evaluate score on the local sweep: $(cat "$TMP/sc_local.log")"
for f in "$LOCAL"/results/noise/*/*/scores.tsv; do
  rel=${f#"$LOCAL"/results/}
  # the run lines: the same numbers (the file lines hold the estimates' times, another on each host)
  cmp <(grep '^run' "$f") <(grep '^run' "results_sc/$rel") || fail "$rel: other scores remotely than locally"
done
scripts/sweep_noise.sh --scores-only --results results_sc --remote two_hosts.txt --ssh "$SSH" 2>"$TMP/sc2.log" \
  || fail "the rerun of the --scores-only sweep failed:"$'\n'"$(cat "$TMP/sc2.log")"
grep -q "6 jobs (6 already finished)" "$TMP/sc2.log" || fail "the rerun did not skip the jobs:"$'\n'"$(cat "$TMP/sc2.log")"
ls "$HOSTS"/host*/ridesense-sweeps >/dev/null 2>&1 && fail "work folders left on the hosts: $(ls -d "$HOSTS"/host*/ridesense-sweeps/*)"
echo "PASS: $TEST_NAME (${SECONDS} s)"
