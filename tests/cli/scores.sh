#!/usr/bin/env bash
# cli_scores: score files (docs/evaluate.md, "Score files"; issue 16). On a 3-run dataset with
# sweep folders (perturbation, noise, tuning; one of them with smoothed states), `evaluate score`
# writes <estimator folder>/scores.tsv and, with --remove-estimates, deletes the estimates; the
# report printed (report.md) and its files (report.json but its timing block, tables/, runs/) are
# byte-identical whether the estimates or the score files are read, and `evaluate table` too. A
# score file whose estimates changed since (other times) is not used while they are there; one of
# another reference dataset is an error naming it. scripts/sweep_noise.sh --scores-only scores
# each job's folder and deletes its estimates; the report is the same as that of the sweep
# without it, and a rerun (--resume) skips the finished jobs.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
BIN=$(dirname "$MBSIM")
cd "$TMP"
run_capture gen "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" --sensors "$ROOT/configs/sensors.yaml" \
  --scenarios "$ROOT/scenarios/smoke.yaml" --out ref --jobs 2
expect_rc 0 "$RC" "mbsim generate" gen
run_capture fit "$BIN/fitmodel" fit --vehicle "$ROOT/configs/vehicle.yaml" --out models/reduced.yaml --samples ""
expect_rc 0 "$RC" "fitmodel fit" fit
run_capture tune "$BIN/tuneq" --model models/reduced.yaml --sensors "$ROOT/configs/sensors.yaml" --data ref \
  --out models/tuning.yaml --calibration-every 1 --no-optimise --jobs 2
expect_rc 0 "$RC" "tuneq" tune

ekf() {  # <out> <ekf-run options...>
  local out=$1
  shift
  run_capture ekf "$BIN/ekf-run" ref --model models/reduced.yaml --tuning models/tuning.yaml \
    --paper "$ROOT/configs/paper_tables.yaml" --out "$out" --jobs 2 --quiet "$@"
  expect_rc 0 "$RC" "ekf-run --out $out $*" ekf
}
mkdir -p a
ekf a/results/baseline
ekf a/results/perturbation/p1 --states-only --smoother rts
ekf a/results/perturbation/p2 --states-only --zr-variance 1e-4
ekf a/results/noise/imu-0.5 --states-only --imu-noise-scale 0.5
ekf a/results/noise/imu-0.25 --states-only --imu-noise-scale 0.25
ekf a/results/noise/deflection-0.5 --states-only --estimator imu+deflection --deflection-noise-scale 0.5
ekf a/results/noise/deflection-0.25 --states-only --estimator imu+deflection --deflection-noise-scale 0.25
ekf a/results/tuning/zr_variance-1e-4 --states-only --estimator imu --zr-variance 1e-4
ekf a/results/tangential/baseline  # full files: its consistency table comes from the score files in b
cp -a a b
cp -a a c

report() {  # <folder holding results> <name>
  (cd "$1" && "$BIN/evaluate" report --results results --reference ../ref --paper "$ROOT/configs/paper_tables.yaml" \
    --tangential-reference ../ref --out out > stdout 2> stderr) || fail "evaluate report in $1: $(cat "$1/stderr")"
  # report.json without its timing block (the report's own time)
  "$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); d.pop('timing'); print(json.dumps(d, sort_keys=True))" \
    "$1/out/report.json" > "$1/report.json.notiming"
  # report.md without its last section (the wall time of each stage)
  sed '/^## Wall time of each stage/,$d' "$1/out/report.md" > "$1/report.md.notiming"
}
report a
for t in table12_rmse_perturbed_symmetric table14_estimator1_imu_noise table16_estimator2_deflection_noise tuning_sensitivity; do
  [[ -s a/out/tables/$t.csv ]] || fail "the estimates' report has no $t"
done
grep -q "imu+rts" a/out/runs/table12_rmse_perturbed_symmetric.csv || fail "no smoothed runs in the perturbed sets' runs CSV"

# --- b: every sweep folder scored, the estimates removed ---------------------------------
sweep_folders=(b/results/perturbation/p1 b/results/perturbation/p2 b/results/noise/imu-0.5 b/results/noise/imu-0.25
               b/results/noise/deflection-0.5/imu+deflection b/results/noise/deflection-0.25 b/results/tuning/zr_variance-1e-4
               b/results/tangential/baseline)
run_capture sc "$BIN/evaluate" score "${sweep_folders[@]}" --reference ref --remove-estimates --jobs 2
expect_rc 0 "$RC" "evaluate score" sc
expect_contains "$(cat sc/stdout)" "b/results/perturbation/p1/imu: 3 estimate files (6 runs) scored into b/results/perturbation/p1/imu/scores.tsv, the estimates removed" "score of p1 (filter and smoother)"
[[ $(find b/results/perturbation b/results/noise b/results/tuning -name '*.h5' | wc -l) == 0 ]] || fail "estimates left after --remove-estimates"
[[ $(find b/results/perturbation b/results/noise b/results/tuning -name scores.tsv | wc -l) == 11 ]] \
  || fail "expected 11 score files: $(find b/results -name scores.tsv)"
[[ $(find b/results/baseline -name '*.h5' | wc -l) == 6 ]] || fail "the baseline must keep its estimates"
[[ $(find b/results/tangential -name '*.h5' | wc -l) == 0 ]] || fail "estimates left in tangential/baseline"
grep -q $'^run\tbump[^\t]*\t[^\t]*\timu\t\t[^\t]*\(\t[^\t]*\)\{24\}\t[1-9][0-9]*\t[1-9][0-9]*\t[0-9]' \
  b/results/tangential/baseline/imu/scores.tsv || fail "no consistency statistics (K, m, mean NIS) in a full folder's score file"
report b
[[ $(grep -Ec "^#+ Consistency: mean NIS and NEES per run .*, results/(baseline|tangential/baseline)$" b/out/report.md) == 2 ]] \
  || fail "expected the consistency tables of the baseline and (from its score files) the tangential reference"
cmp a/report.md.notiming b/report.md.notiming || fail "report.md differs between estimates and score files: $(diff a/report.md.notiming b/report.md.notiming | head)"
cmp a/report.json.notiming b/report.json.notiming || fail "report.json differs between estimates and score files"
diff -r a/out/tables b/out/tables > /dev/null || fail "tables/*.csv differ between estimates and score files"
diff -r a/out/runs b/out/runs > /dev/null || fail "runs/*.csv differ between estimates and score files"
# the Markdown printed is report.md
cmp <(sed '/^## Wall time of each stage/,$d' a/out/report.md) <(sed -n '/^# ridesense/,$p' b/stdout | sed '/^## Wall time of each stage/,$d') \
  || fail "the report printed is not report.md"

# evaluate table reads the score files too (the foreign-car study's tables of the perturbed sets)
for d in a b; do
  run_capture "tab_$d" "$BIN/evaluate" table "$d/results/perturbation/p1/imu" "$d/results/perturbation/p2" --reference ref \
    --relative --runs-csv "$d.runs.csv"
  expect_rc 0 "$RC" "evaluate table in $d" "tab_$d"
done
cmp tab_a/stdout tab_b/stdout || fail "evaluate table: another table from the score files"
cmp <(sed 's#,a/results/#,results/#' a.runs.csv) <(sed 's#,b/results/#,results/#' b.runs.csv) \
  || fail "evaluate table --runs-csv: other per-run errors from the score files"

# --- c: scored with the estimates kept; a stale score file is not used while they are there ----
run_capture sc2 "$BIN/evaluate" score c/results/perturbation --reference ref
expect_rc 2 "$RC" "a folder of folders of estimator folders" sc2
expect_contains "$(cat sc2/stderr)" "c/results/perturbation/p1 holds folders (expected estimator folders" "message"
[[ $(find c -name scores.tsv | wc -l) == 0 ]] || fail "a score file written before the error"
run_capture sc3 "$BIN/evaluate" score c/results/perturbation/p1 c/results/perturbation/p2 c/results/noise/imu-0.5 --reference ref
expect_rc 0 "$RC" "evaluate score, estimates kept" sc3
[[ -s c/results/perturbation/p1/imu/scores.tsv && -s c/results/perturbation/p1/imu/bump_v10.0_h0.05_l1.00_both.h5 ]] \
  || fail "score without --remove-estimates: scores.tsv and the estimates expected"
# every number of p1/imu's score file made wrong: the report must not read them once an estimate changed
"$PY" - c/results/perturbation/p1/imu/scores.tsv <<'PY'
import sys
p = sys.argv[1]
out = []
for line in open(p):
    f = line.rstrip("\n").split("\t")
    if f[0] == "run":
        f[6:30] = ["1e9"] * 24  # the errors (the consistency fields after them stay)
    out.append("\t".join(f))
open(p, "w").write("\n".join(out) + "\n")
PY
cp -a c c_used
touch -d '2001-01-01' c/results/perturbation/p1/imu/bump_v10.0_h0.05_l1.00_both.h5
report c
cmp a/report.md.notiming c/report.md.notiming || fail "a stale score file (an estimate touched since) was used"
# ... while, the estimates unchanged, it is used (the proof that the report reads it)
report c_used
grep -q "1e+09" c_used/out/runs/table12_rmse_perturbed_symmetric.csv || fail "a current score file was not read"

# a score file of another reference dataset: an error naming it (one line, exit 2)
sed -i 's/^\(run\t[^\t]*\t[^\t]*\t[^\t]*\t[^\t]*\t\)[^\t]*/\1not-this-fingerprint/' b/results/noise/imu-0.5/imu/scores.tsv
(cd b && "$BIN/evaluate" report --results results --reference ../ref --paper "$ROOT/configs/paper_tables.yaml" --out out2 \
  > stdout2 2> stderr2) && fail "a score file of another dataset accepted"
[[ $(wc -l < b/stderr2) == 1 ]] || fail "the error should be one line: $(cat b/stderr2)"
expect_contains "$(cat b/stderr2)" "results/noise/imu-0.5/imu/scores.tsv:" "the score file named"
expect_contains "$(cat b/stderr2)" "fingerprint 'not-this-fingerprint'" "the fingerprint named"
run_capture bad1 "$BIN/evaluate" score nowhere --reference ref
expect_rc 2 "$RC" "a missing folder" bad1
expect_contains "$(cat bad1/stderr)" "nowhere: no such folder (expected an estimator folder or a folder of them)" "missing folder"

# --- the sweep script with --scores-only against the one without ------------------------------
command -v parallel >/dev/null || { echo "SKIP (the sweep part): GNU parallel is not installed"; echo "PASS: $TEST_NAME"; exit 0; }
sweep() {  # <results> [options]
  local results=$1
  shift
  # (the sweep scripts run from the repository root: absolute paths)
  "$ROOT/scripts/sweep_noise.sh" --results "$TMP/$results" --data "$TMP/ref" --models "$TMP/models" --bin "$BIN" --jobs 2 "$@" \
    > "$results.sweep.log" 2>&1 || fail "sweep_noise.sh $*: $(tail -3 "$results.sweep.log")"
}
mkdir -p s1 s2
cp -a a/results/baseline s1/ && mkdir -p s1/results && mv s1/baseline s1/results/
cp -a s1/results s2/
sweep s1/results
sweep s2/results --scores-only
grep -q "score .*--remove-estimates" s2/results/sweeps/noise/jobs.txt || fail "--scores-only: no scoring in the job list"
[[ $(find s2/results/noise -name '*.h5' | wc -l) == 0 ]] || fail "--scores-only left estimates"
[[ $(find s2/results/noise -name scores.tsv | wc -l) == 6 ]] || fail "--scores-only: expected 6 score files"
[[ $(find s1/results/noise -name '*.h5' | wc -l) == 18 ]] || fail "without --scores-only the estimates stay"
report s1
report s2
cmp s1/report.md.notiming s2/report.md.notiming || fail "sweep --scores-only: another report"
cmp s1/report.json.notiming s2/report.json.notiming || fail "sweep --scores-only: another report.json"
sweep s2/results --scores-only
expect_contains "$(cat s2/results.sweep.log)" "6 jobs (6 already finished)" "a rerun skips the finished jobs"
echo "PASS: $TEST_NAME"
