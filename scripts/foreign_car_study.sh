#!/usr/bin/env bash
# The foreign-car study of issue 14 (docs/logs.md): from each reference run of a folder,
# `mbsim export-log` writes the log a car would have recorded (IMU away from the CG and turned,
# biased, 100 Hz, 2 % of the samples dropped), once with everything and once per effect alone;
# `ekf-run --log` estimates from each log knowing only the nominal vehicle and the nominal
# mounting; `evaluate table` scores the estimates against the truth kept apart (the reference
# files). Ends with Tables 10-11's mean RMSE per variant beside the reference's own 250 Hz IMU at
# the CG (the ekf-run baseline of the same runs) and the ratio.
#
# Usage: scripts/foreign_car_study.sh [reference folder] [baseline results folder] [out folder]
#   defaults: data/reference results/baseline results/foreign
# Needs build/apps/{mbsim,ekf-run,evaluate}, models/reduced.yaml and models/tuning.yaml.
set -euo pipefail
cd "$(dirname "$0")/.."
ref=${1:-data/reference}
baseline=${2:-results/baseline}
out=${3:-results/foreign}
logs=${LOGS_DIR:-data/logs/$(basename "$out")}
# The logs (712 CSV files, 101 MB for the whole study) are removed at the end when this script made
# their folder (it marks it with a file .temporary; a rerun after an interrupted one finishes the
# folder and removes it): the study's outputs are its tables, and a rerun exports the logs again
# (about 35 s of its ~130 s). KEEP_LOGS=1 keeps them, and a folder that was there before is kept
# (a rerun then reuses its logs).
if [[ ! -d $logs ]]; then
  mkdir -p "$logs"
  : > "$logs/.temporary"
fi
bin=${BIN:-build/apps}
jobs=${JOBS:-$(nproc)}
# The estimate files are removed once scored (1.2 MB per 5 s run and estimator: 2.5 GB for the
# whole study); KEEP_ESTIMATES=1 keeps them (for plots).
keep=${KEEP_ESTIMATES:-0}
drop() { [[ $keep == 1 ]] || rm -rf "$@"; }
lead_in=0.9        # s: the paper's runs reach the obstacle at 1.0 s
position="0.3 0.2 0.1"   # the nominal mounting the estimator is told (m from the CG)

# variant name, then export-log flags (every effect off, then the one(s) switched on).
off="--imu-position 0 0 0 --imu-rotation-deg 0 0 0 --accelerometer-bias 0 0 0 --gyroscope-bias 0 0 0 --drop-fraction 0"
declare -A export_flags=(
  [ideal100]="$off"
  [calibration]="$off"
  [lever_arm]="--imu-rotation-deg 0 0 0 --accelerometer-bias 0 0 0 --gyroscope-bias 0 0 0 --drop-fraction 0"
  [rotation]="--imu-position 0 0 0 --accelerometer-bias 0 0 0 --gyroscope-bias 0 0 0 --drop-fraction 0"
  [biases]="--imu-position 0 0 0 --imu-rotation-deg 0 0 0 --drop-fraction 0"
  [dropouts]="--imu-position 0 0 0 --imu-rotation-deg 0 0 0 --accelerometer-bias 0 0 0 --gyroscope-bias 0 0 0"
  [foreign]=""
  [lever_arm_untold]="--imu-rotation-deg 0 0 0 --accelerometer-bias 0 0 0 --gyroscope-bias 0 0 0 --drop-fraction 0"
  [biases_uncalibrated]="--imu-position 0 0 0 --imu-rotation-deg 0 0 0 --drop-fraction 0"
)
# What the estimator is told: the mounting's position where the IMU is away from the CG, and a
# lead-in calibration where there are biases to find. The 0.5 deg yaw is not told (a misalignment
# the user does not know; gravity cannot show a yaw, so a calibration would not find it either).
# `calibration` is the ideal log with the lead-in calibration: what calibrating costs by itself;
# `lever_arm_untold` and `biases_uncalibrated` what the filter does when it is not told.
declare -A ekf_flags=(
  [ideal100]=""
  [calibration]="--lead-in $lead_in"
  [lever_arm]="--imu-position $position"
  [rotation]=""
  [biases]="--lead-in $lead_in"
  [dropouts]=""
  [foreign]="--imu-position $position --lead-in $lead_in"
  [lever_arm_untold]=""
  [biases_uncalibrated]=""
)
variants=(ideal100 calibration lever_arm rotation biases dropouts foreign lever_arm_untold biases_uncalibrated)

mkdir -p "$out"
summary="$out/summary.md"
: > "$summary.tmp"
for v in "${variants[@]}"; do
  mkdir -p "$logs/$v"
  # One export per reference run, in parallel; an existing log is kept (a rerun only does what is missing).
  find "$ref" -maxdepth 1 -name '*.h5' | sort | \
    parallel -j "$jobs" --halt now,fail=1 \
      "test -s $logs/$v/{/.}.csv || $bin/mbsim export-log {} -o $logs/$v/{/.}.csv --truth $logs/$v/{/.}.truth.yaml ${export_flags[$v]} > /dev/null"
  # shellcheck disable=SC2086
  "$bin/ekf-run" --log "$logs/$v" -o "$out/$v" --states-only -q -j "$jobs" ${ekf_flags[$v]} > "$out/$v.ekf_run.md"
  for e in imu imu+deflection; do
    "$bin/evaluate" table "$out/$v/$e" --reference "$ref" --no-fingerprint-check --group-by symmetry \
      --csv "$out/$v.$e.csv" > "$out/$v.$e.md"
  done
  drop "$out/$v"
done
for e in imu imu+deflection; do
  "$bin/evaluate" table "$baseline/$e" --reference "$ref" --group-by symmetry --csv "$out/baseline.$e.csv" \
    > "$out/baseline.$e.md"
done
/usr/bin/python3 scripts/foreign_car_summary.py "$out" "${variants[@]}" > "$summary.tmp"

# The same foreign-car logs estimated with the perturbed models of the perturbation sweep (a car
# that is not the nominal vehicle, Tables 12-13), beside the reference IMU with those models
# (results/perturbation/p<k>), pooled over the paper's five sets.
perturbed_dirs=()
baseline_dirs=()
for k in 1 2 3 4 5; do
  model=models/perturbed/reduced_p$k.yaml
  [[ -f $model && -d $baseline/../perturbation/p$k ]] || continue
  # shellcheck disable=SC2086
  "$bin/ekf-run" --log "$logs/foreign" --model "$model" --allow-model-mismatch -o "$out/perturbed/p$k" \
    --states-only -q -j "$jobs" ${ekf_flags[foreign]} > "$out/perturbed_p$k.ekf_run.md" || true
  perturbed_dirs+=("$out/perturbed/p$k")
  baseline_dirs+=("$baseline/../perturbation/p$k")
done
if ((${#perturbed_dirs[@]})); then
  for e in imu imu+deflection; do
    "$bin/evaluate" table "${perturbed_dirs[@]/%//$e}" --reference "$ref" --no-fingerprint-check \
      --group-by symmetry --csv "$out/perturbed_foreign.$e.csv" > /dev/null
    "$bin/evaluate" table "${baseline_dirs[@]/%//$e}" --reference "$ref" --group-by symmetry \
      --csv "$out/perturbed_reference.$e.csv" > /dev/null
  done
  drop "$out/perturbed"
  /usr/bin/python3 scripts/foreign_car_summary.py --pair "$out" perturbed_reference perturbed_foreign \
    "Perturbed models p1-p${#perturbed_dirs[@]} (pooled): foreign-car logs against the reference IMU with the same models" \
    >> "$summary.tmp"
fi

# ISO 8608 roads (data/random, 20 s, the road from 1.0 s: the same 0.9 s flat lead-in).
random_ref=${RANDOM_REF:-data/random}
random_base=${RANDOM_BASE:-$baseline/../random}
if [[ -d $random_ref && -d $random_base ]]; then
  for v in ideal100 foreign; do
    mkdir -p "$logs/random_$v"
    find "$random_ref" -maxdepth 1 -name '*.h5' | sort | \
      parallel -j "$jobs" --halt now,fail=1 \
        "test -s $logs/random_$v/{/.}.csv || $bin/mbsim export-log {} -o $logs/random_$v/{/.}.csv --truth $logs/random_$v/{/.}.truth.yaml ${export_flags[$v]} > /dev/null"
    # shellcheck disable=SC2086
    "$bin/ekf-run" --log "$logs/random_$v" -o "$out/random_$v" --states-only -q -j "$jobs" \
      --vehicle configs/vehicle_endstops.yaml ${ekf_flags[$v]} > "$out/random_$v.ekf_run.md"
    for e in imu imu+deflection; do
      "$bin/evaluate" table "$out/random_$v/$e" --reference "$random_ref" --no-fingerprint-check \
        --group-by all --csv "$out/random_$v.$e.csv" > /dev/null
    done
    drop "$out/random_$v"
  done
  for e in imu imu+deflection; do
    "$bin/evaluate" table "$random_base/$e" --reference "$random_ref" --group-by all \
      --csv "$out/random_reference.$e.csv" > /dev/null
  done
  /usr/bin/python3 scripts/foreign_car_summary.py --pair "$out" random_reference random_foreign \
    "ISO 8608 roads (32 runs of 20 s): foreign-car logs against the reference IMU" >> "$summary.tmp"
  /usr/bin/python3 scripts/foreign_car_summary.py --pair "$out" random_ideal100 random_foreign \
    "ISO 8608 roads: foreign-car logs against ideal 100 Hz logs at the CG" >> "$summary.tmp"
fi
mv "$summary.tmp" "$summary"
if [[ -f $logs/.temporary && ${KEEP_LOGS:-0} != 1 ]]; then
  rm -rf "$logs"
  rmdir "$(dirname "$logs")" 2> /dev/null || true
fi
cat "$summary"
