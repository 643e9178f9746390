#!/usr/bin/env bash
# cli_determinism: the same inputs and seed give the same outputs, bit for bit, run after run and
# whatever the number of threads: `mbsim generate` (every dataset and attribute except
# /solver@wall_time_s, over --jobs 1, 1 again and 2), `fitmodel fit` (the model YAML and the
# samples CSV, byte for byte), `tuneq` (the tuning YAML, --jobs 1, 1, 2) and `ekf-run` (every
# estimate file byte for byte and the RMSE tables, --jobs 1, 1, 2). And the comparison can see a
# difference: another master seed changes the noisy sensor signals and nothing of the truth.
#
# Inputs: scenarios/smoke.yaml (3 short runs). fitmodel, tuneq and ekf-run are taken from the
# folder of the mbsim binary.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
source "$(dirname "${BASH_SOURCE[0]}")/h5_compare.sh"

BIN=$(dirname "$MBSIM")
for tool in fitmodel tuneq ekf-run; do
  [[ -x $BIN/$tool ]] || fail "$BIN/$tool is not built (expected beside mbsim)"
done

same_bytes() {  # same_bytes <a> <b> <what>
  cmp "$1" "$2" >/dev/null || fail "$3: $1 and $2 differ ($(cmp "$1" "$2" 2>&1 | head -1))"
}
same_file_sets() {  # same_file_sets <dir a> <dir b> <what>: the same relative paths
  diff <(cd "$1" && find . -type f | sort) <(cd "$2" && find . -type f | sort) >/dev/null ||
    fail "$3: different files in $1 and $2:"$'\n'"$(diff <(cd "$1" && find . -type f | sort) <(cd "$2" && find . -type f | sort))"
}

# --- mbsim generate -------------------------------------------------------------------------------
generate() {  # generate <out> <jobs> [<sensors>]
  run_capture "$TMP/gen" "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" \
    --sensors "${3:-$ROOT/configs/sensors.yaml}" --scenarios "$ROOT/scenarios/smoke.yaml" \
    --out "$1" --jobs "$2" --quiet
  expect_rc 0 "$RC" "mbsim generate --jobs $2 -> $1" "$TMP/gen"
}
generate "$TMP/ref_a" 1
generate "$TMP/ref_b" 1
generate "$TMP/ref_c" 2
same_file_sets "$TMP/ref_a" "$TMP/ref_b" "mbsim generate, two runs"
same_file_sets "$TMP/ref_a" "$TMP/ref_c" "mbsim generate, --jobs 1 vs 2"
n=0
for f in "$TMP"/ref_a/*.h5; do
  id=$(basename "$f")
  same_reference_file "$f" "$TMP/ref_b/$id" "mbsim generate, two runs with --jobs 1: $id"
  same_reference_file "$f" "$TMP/ref_c/$id" "mbsim generate, --jobs 1 vs --jobs 2: $id"
  n=$((n + 1))
done
((n == 3)) || fail "mbsim generate: expected 3 files from scenarios/smoke.yaml, found $n"

# The comparison is not blind: another master seed changes the noisy signals, not the truth.
sed 's/^master_seed: [0-9]*/master_seed: 12345/' "$ROOT/configs/sensors.yaml" >"$TMP/sensors_other_seed.yaml"
grep -q '^master_seed: 12345' "$TMP/sensors_other_seed.yaml" || fail "could not change master_seed in a copy of configs/sensors.yaml"
generate "$TMP/ref_seed" 2 "$TMP/sensors_other_seed.yaml"
f=$(find "$TMP/ref_a" -name '*.h5' | sort | head -1)
id=$(basename "$f")
if have_python_modules h5py numpy; then
  diffs=$(h5_differences "$f" "$TMP/ref_seed/$id" "${REFERENCE_RUN_DEPENDENT[@]}") &&
    fail "another master seed: $id came out identical"
  for expected in "/sensors/accelerometer: data differ" "/@seed"; do
    expect_contains "$diffs" "$expected" "another master seed: differences of $id"
  done
  expect_not_contains "$diffs" "/truth/z: data differ" "another master seed: differences of $id (the truth must not change)"
else
  echo "NOTE: $PY with h5py not available: another master seed only checked to change the file"
  ! differ_in_one_double "$f" "$TMP/ref_seed/$id" || fail "another master seed: $id differs in at most one float64"
fi

# --- fitmodel fit -------------------------------------------------------------------------------
for k in 1 2; do
  run_capture "$TMP/fit" "$BIN/fitmodel" fit --vehicle "$ROOT/configs/vehicle.yaml" \
    -o "$TMP/model_$k/reduced.yaml" --samples "$TMP/model_$k/samples.csv"
  expect_rc 0 "$RC" "fitmodel fit ($k)" "$TMP/fit"
done
same_bytes "$TMP/model_1/reduced.yaml" "$TMP/model_2/reduced.yaml" "fitmodel fit, two runs: the model"
same_bytes "$TMP/model_1/samples.csv" "$TMP/model_2/samples.csv" "fitmodel fit, two runs: the samples CSV"
MODEL=$TMP/model_1/reduced.yaml

# --- tuneq --------------------------------------------------------------------------------------
tune() {  # tune <out> <jobs> [tuneq flags]
  run_capture "$TMP/tune" "$BIN/tuneq" --model "$MODEL" --sensors "$ROOT/configs/sensors.yaml" \
    --data "$TMP/ref_a" -o "$1" --calibration-every 1 --iterations 4 --jobs "$2" "${@:3}"
  expect_rc 0 "$RC" "tuneq --jobs $2 ${*:3}" "$TMP/tune"
}
tune "$TMP/tuning_a.yaml" 1
tune "$TMP/tuning_b.yaml" 1
tune "$TMP/tuning_c.yaml" 2
same_bytes "$TMP/tuning_a.yaml" "$TMP/tuning_b.yaml" "tuneq, two runs with --jobs 1"
same_bytes "$TMP/tuning_a.yaml" "$TMP/tuning_c.yaml" "tuneq, --jobs 1 vs --jobs 2"
grep -q process_noise_scale "$TMP/tuning_a.yaml" && fail "tuneq without --q-scale wrote a process_noise_scale"
# Q's consistency scale (tuneq --q-scale): its bisection, the same bytes with 1 and 2 jobs
tune "$TMP/tuning_q1.yaml" 1 --q-scale --scale-iterations 3
grep -q "Q x .*(median NEES / 30 = 1)" "$TMP/tune/stdout" || fail "tuneq --q-scale: no 'Q x' line: $(cat "$TMP/tune/stdout")"
tune "$TMP/tuning_q2.yaml" 2 --q-scale --scale-iterations 3
same_bytes "$TMP/tuning_q1.yaml" "$TMP/tuning_q2.yaml" "tuneq --q-scale, --jobs 1 vs --jobs 2"
[[ $(grep -c "^    process_noise_scale:" "$TMP/tuning_q1.yaml") == 2 ]] || fail "tuneq --q-scale: expected a process_noise_scale per estimator"

# --- ekf-run ------------------------------------------------------------------------------------
ekf() {  # ekf <out> <jobs>
  run_capture "$TMP/ekf_$(basename "$1")" "$BIN/ekf-run" "$TMP/ref_a" --model "$MODEL" \
    --tuning "$TMP/tuning_a.yaml" --paper "$ROOT/configs/paper_tables.yaml" -o "$1" --jobs "$2" --quiet
  expect_rc 0 "$RC" "ekf-run --jobs $2" "$TMP/ekf_$(basename "$1")"
}
ekf "$TMP/est_a" 1
ekf "$TMP/est_b" 1
ekf "$TMP/est_c" 2
same_file_sets "$TMP/est_a" "$TMP/est_b" "ekf-run, two runs"
same_file_sets "$TMP/est_a" "$TMP/est_c" "ekf-run, --jobs 1 vs 2"
n=0
while IFS= read -r f; do
  rel=${f#"$TMP/est_a/"}
  same_bytes "$f" "$TMP/est_b/$rel" "ekf-run, two runs with --jobs 1: $rel"
  same_bytes "$f" "$TMP/est_c/$rel" "ekf-run, --jobs 1 vs --jobs 2: $rel"
  n=$((n + 1))
done < <(find "$TMP/est_a" -name '*.h5' | sort)
((n == 6)) || fail "ekf-run: expected 6 estimate files (3 runs x 2 estimators), found $n"
for other in est_b est_c; do
  diff <(grep '^|' "$TMP/ekf_est_a/stdout") <(grep '^|' "$TMP/ekf_$other/stdout") >"$TMP/tables.diff" ||
    fail "ekf-run: the RMSE tables of est_a and $other differ:"$'\n'"$(head -20 "$TMP/tables.diff")"
done

echo "cli_determinism: ok (3 reference files, model, samples, tuning, 6 estimate files; --jobs 1, 1, 2)"
