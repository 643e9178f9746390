#!/usr/bin/env bash
# cli_evaluate: the chain generate -> fit -> tuneq -> ekf-run -> evaluate on a 3-run dataset:
# `evaluate report` writes report.md/json and the table CSVs, reports the tables without inputs
# as not run, and its report.json holds Tables 10-11 keyed like the paper's; `evaluate table`
# groups by a scenario field; a second ekf-run reuses the finished estimate files; the
# consistency table reads the full baseline files; a results/paper_estimator folder gets its own
# block of tables; a missing tangential reference makes its tables "not run", unless it was named
# with --tangential-reference (exit 2); bad inputs (unknown group field, missing folder, foreign
# file) give exit 2 and a one-line reason.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
BIN=$(dirname "$MBSIM")
cd "$TMP"
cat >scn.yaml <<'YAML'
format: ridesense-scenarios
version: 1
defaults: {obstacle_time_s: 0.3, duration_s: 1.2}
runs:
  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.00, side: both}
  - {shape: pothole, speed_mps: 7.5, height_m: 0.05, length_m: 1.00, side: left}
  - {shape: bump, speed_mps: 5.0, height_m: 0.05, length_m: 1.25, side: right}
YAML
run_capture gen "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" --sensors "$ROOT/configs/sensors.yaml" \
  --scenarios scn.yaml --out ref --jobs 2
expect_rc 0 "$RC" "mbsim generate" gen
run_capture fit "$BIN/fitmodel" fit --vehicle "$ROOT/configs/vehicle.yaml" --out models/reduced.yaml
expect_rc 0 "$RC" "fitmodel fit" fit
run_capture tune "$BIN/tuneq" --model models/reduced.yaml --sensors "$ROOT/configs/sensors.yaml" --data ref \
  --out models/tuning.yaml --calibration-every 1 --no-optimise --jobs 2
expect_rc 0 "$RC" "tuneq" tune
run_capture ekf "$BIN/ekf-run" ref --model models/reduced.yaml --tuning models/tuning.yaml \
  --paper "$ROOT/configs/paper_tables.yaml" --out results/baseline --jobs 2 --quiet
expect_rc 0 "$RC" "ekf-run" ekf
expect_contains "$(cat ekf/stdout)" "6 estimator runs (0 failed, 0 reused" "first ekf-run"
run_capture ekf2 "$BIN/ekf-run" ref --model models/reduced.yaml --tuning models/tuning.yaml \
  --paper "$ROOT/configs/paper_tables.yaml" --out results/baseline --jobs 2 --quiet
expect_contains "$(cat ekf2/stdout)" "6 estimator runs (0 failed, 6 reused" "second ekf-run reuses the files"
# a changed override is not a reuse
run_capture ekf3 "$BIN/ekf-run" ref --model models/reduced.yaml --tuning models/tuning.yaml --estimator imu \
  --zr-variance 1e-4 --paper "$ROOT/configs/paper_tables.yaml" --out results/baseline --jobs 2 --quiet
expect_contains "$(cat ekf3/stdout)" "3 estimator runs (0 failed, 0 reused" "an override re-runs the filter"
run_capture ekf4 "$BIN/ekf-run" ref --model models/reduced.yaml --tuning models/tuning.yaml \
  --paper "$ROOT/configs/paper_tables.yaml" --out results/baseline --jobs 2 --quiet
expect_contains "$(cat ekf4/stdout)" "6 estimator runs (0 failed, 3 reused" "estimator 1 re-run without the override"

run_capture rep "$BIN/evaluate" report --results results --reference ref --paper "$ROOT/configs/paper_tables.yaml" --out out
expect_rc 0 "$RC" "evaluate report" rep
for f in out/report.md out/report.json out/tables/table10_rmse_symmetric.csv out/tables/table11_rmse_asymmetric.csv \
  out/runs/table11_rmse_asymmetric.csv; do
  [[ -s $f ]] || fail "evaluate report did not write $f"
done
md=$(cat out/report.md)
expect_contains "$md" "Table 10: RMSE, symmetric runs" "report.md"
expect_contains "$md" "(not run: no open-loop files in results/openloop)" "Table 6 without inputs"
expect_contains "$md" "(not run: no estimate files under results/perturbation)" "Table 12 without inputs"
json=$(cat out/report.json)
expect_contains "$json" '"table10_rmse_symmetric": {"estimator1": {"pitch": [' "report.json Table 10"
expect_contains "$json" '"table11_rmse_asymmetric": {"estimator1": {"pitch": [' "report.json Table 11"
expect_contains "$json" '"roll": [' "report.json asymmetric roll"
# the per-run CSV behind Tables 10-11 lists every baseline run
[[ $(grep -c "^[a-z_0-9.]*,imu," out/runs/table11_rmse_asymmetric.csv) == 3 ]] || fail "per-run CSV: expected the 3 imu runs"
# python's json module (stdlib) must accept it
python3 -c "import json,sys; d=json.load(open('out/report.json')); assert 'timing' in d and 'evaluate' in d['timing']" \
  || fail "report.json is not valid JSON with a timing block"

# The consistency table (full baseline files), the blocks of the other variant and reference.
expect_contains "$md" "## Consistency: mean NIS and NEES per run" "consistency table"
expect_contains "$md" "| 1 (imu) | all | 3 |" "consistency row of estimator 1"
"$PY" - out/report.json <<'PY' || fail "report.json: consistency block or not_run entries wrong"
import json, sys
d = json.load(open(sys.argv[1]))
c = d["consistency"]["estimator1"]["all"]
assert c["runs"] == 3 and c["nis"]["runs"] == 3 and c["nees"]["runs"] == 3 and c["nees"]["expected"] == 30, c
assert 0 < c["nis"]["band_low_min"] < 1 < c["nis"]["band_high_max"], c
# The physical sensors' rows alone: 4 of estimator 1's 13 (accelerometer y/z, gyroscope x/y).
assert c["nis_sensors"]["runs"] == 3 and c["nis_sensors"]["expected"] == 4, c
assert d["consistency"]["estimator2"]["all"]["nis_sensors"]["expected"] == 8, d["consistency"]["estimator2"]
assert "paper_estimator" in d["not_run"] and "tangential_reference" in d["not_run"], d["not_run"]
assert d["missing_total"] == 0 and d["missing"] == [], (d["missing_total"], d["missing"])
PY
mkdir -p results/paper_estimator
cp -r results/baseline results/paper_estimator/baseline
run_capture rep2 "$BIN/evaluate" report --results results --reference ref --paper "$ROOT/configs/paper_tables.yaml" \
  --tangential-reference ref --out out2
expect_rc 0 "$RC" "evaluate report with a paper_estimator folder" rep2
"$PY" - out/report.json out2/report.json <<'PY' || fail "paper_estimator block: not the default's numbers"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert b["paper_estimator"]["table10_rmse_symmetric"] == a["table10_rmse_symmetric"]
assert b["paper_estimator"]["consistency"] == a["consistency"]
assert "table14_estimator1_imu_noise" in b["paper_estimator"]["not_run"]
assert "tangential_reference" in b["not_run"]  # the reference is there, results/tangential is not
PY
[[ -s out2/tables/paper_estimator/table11_rmse_asymmetric.csv ]] || fail "no tables/paper_estimator/table11_rmse_asymmetric.csv"
run_capture bad0 "$BIN/evaluate" report --results results --reference ref --paper "$ROOT/configs/paper_tables.yaml" \
  --tangential-reference nowhere --out out3
expect_rc 2 "$RC" "a missing --tangential-reference" bad0
expect_contains "$(cat bad0/stderr)" "--tangential-reference: nowhere: not a folder" "missing tangential reference named"

run_capture tab "$BIN/evaluate" table results/baseline --reference ref --group-by speed
expect_rc 0 "$RC" "evaluate table" tab
expect_contains "$(cat tab/stdout)" "| imu | 5.0 | 1 |" "grouped by speed"
run_capture rel "$BIN/evaluate" table results/baseline/imu --reference ref --relative --csv rel.csv
expect_rc 0 "$RC" "evaluate table --relative" rel
[[ -s rel.csv ]] || fail "--csv not written"

run_capture bad1 "$BIN/evaluate" table results/baseline --reference ref --group-by colour
expect_rc 2 "$RC" "unknown group field" bad1
expect_contains "$(cat bad1/stderr)" "unknown group field 'colour'" "unknown group field message"
run_capture bad2 "$BIN/evaluate" table nowhere --reference ref
expect_rc 2 "$RC" "missing folder" bad2
expect_contains "$(cat bad2/stderr)" "nowhere: no such file or folder" "missing folder message"
run_capture bad3 "$BIN/evaluate" table ref/bump_v10.0_h0.05_l1.00_both.h5 --reference ref
expect_rc 2 "$RC" "a reference file given as an estimate" bad3
expect_contains "$(cat bad3/stderr)" "bump_v10.0_h0.05_l1.00_both.h5" "foreign file named"
[[ $(wc -l <bad3/stderr) == 1 ]] || fail "the error should be one line: $(cat bad3/stderr)"
echo "PASS: $TEST_NAME"
