#!/usr/bin/env bash
# Reproduce the paper's pipeline on the shipped defaults; what it does, its stages and flags:
# usage() below (scripts/reproduce.sh --help prints it).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
readonly TAG=reproduce.sh

usage() {
  cat <<'EOF'
Reproduce the paper's pipeline on the shipped defaults, from a fresh Debian 12 machine:
install what is missing, build, run every stage and every sweep, and print every table of the
paper (6, 8-16), ours beside theirs.

  scripts/reproduce.sh [--jobs N] [--force]

Stages:
  deps          scripts/install_deps.sh (apt-get, only what is missing)
  build         Release build in build/ of the six tools only (target ridesense_tools: mbsim,
                fitmodel, tuneq, ekf-run, observability, evaluate); the tests and benchmarks
                are scripts/test.sh's
  static        mbsim static: the static equilibrium of the paper's vehicle
  generate      mbsim generate: the 72-run reference dataset of Table 4 in data/reference
  summary       mbsim summary: every file checked
  fit           fitmodel fit: the reduced model -> models/reduced.yaml
  openloop      fitmodel openloop: Table 6 -> results/openloop
  tuneq         tuneq: Q, R, sigma^2(zr_dot) -> models/tuning.yaml (the default, improved filter)
  tuneq-paper   tuneq --variant paper -> models/tuning_paper.yaml (the paper's filter exactly)
  ekf-run       both estimators over the 72 runs, with the RTS smoother -> results/baseline/<estimator>/,
                kept as score files with the comfort metrics (evaluate score --comfort-vehicle
                --remove-estimates) but the estimate files of the two runs the figures plot
  ekf-run-paper the same with the paper's filter -> results/paper_estimator/baseline/<estimator>/,
                kept as score files only (evaluate score --remove-estimates: the errors and the
                consistency statistics the report reads; re-run ekf-run for the estimates)
  observability ranks of Tables 8-9 -> results/observability
  generate-tangential  mbsim generate with configs/vehicle_tangential.yaml (tangential tyre
                forces) -> data/reference_tangential, then mbsim summary of it
  ekf-run-tangential   both tunings on it -> results/tangential/baseline,
                results/paper_estimator/tangential/baseline (Tables 10-11 on it; score files
                only, as ekf-run-paper)
  perturbation  scripts/sweep_perturbation.sh --sets 25: the paper's 5 perturbed vehicles (Tables
                12-13) and 20 more (pooled apart), re-fitted models
  noise         scripts/sweep_noise.sh: 0.5 and 0.25 of the sensor noise (Tables 14-16)
  tuning        scripts/sweep_tuning.sh: sigma^2(zr_dot) and dummy variances (Figs. 16-18)
                (the sweeps run with --scores-only: each folder keeps its per-run score
                files, not its estimate files; docs/sweeps.md)
  random-roads  mbsim generate of scenarios/random.yaml (ISO 8608 classes A-D, 4 speeds, 2 seeds,
                20 s, end-stops on: configs/vehicle_endstops.yaml) -> data/random, both
                estimators and the RTS smoother -> results/random/<estimator>/ (docs/roads.md),
                score files with the road and comfort metrics, the estimates of one road kept
  foreign-car   scripts/foreign_car_study.sh: sensor logs of a foreign car (mbsim export-log) of
                the 72 runs, the perturbed models and the random roads, ekf-run --log, scored
                against the truth kept apart -> results/foreign/summary.md (docs/logs.md)
  perturbation-paper, noise-paper  the two sweeps with models/tuning_paper.yaml (the paper's
                5 perturbed sets) -> results/paper_estimator/{perturbation,noise}
  figures       plots into results/figures
  evaluate      evaluate report: every table, both estimators, the comfort and IRI section
                (docs/comfort.md) -> results/report.{md,json}, results/tables/*.csv
Complete, up-to-date files are skipped (dataset files, estimate files, finished sweep jobs),
so a second run only redoes what changed (--force regenerates the dataset and re-runs the
filters). Ends with every table, ours beside the paper's (results/report.md), and the wall
time of each stage (also in report.json's "timing" block).
EOF
}

jobs="$(rs_nproc)"
force=()
while (($# > 0)); do
  case "$1" in
    --jobs) rs_need_value "${TAG}" "$1" $#; jobs="$2"; shift ;;
    --jobs=*) jobs="${1#--jobs=}" ;;
    --force) force=(--force) ;;
    -h | --help) usage; exit 0 ;;
    *) rs_usage_die "${TAG}" "unknown argument '$1'" ;;
  esac
  shift
done
rs_require_positive_int "${TAG}" --jobs "${jobs}"

root="$(rs_repo_root)"
cd "${root}"
mbsim=build/apps/mbsim

names=() ; times=()
t_all="$(rs_now_us)"
mkdir -p results
timing=results/timing.txt
: > "${timing}"
stage() {
  local name="$1" start us
  shift
  echo
  echo "== ${name}: $*"
  start="$(rs_now_us)"
  "$@"
  us="$(($(rs_now_us) - start))"
  names+=("${name}")
  times+=("${us}")
  printf '%s %d.%06d\n' "${name}" "$((us / 1000000))" "$((us % 1000000))" >> "${timing}"
}

stage deps ./scripts/install_deps.sh
stage configure cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
# Only what the stages run: the six tools, target ridesense_tools of apps/CMakeLists.txt (tests and
# benchmarks are scripts/test.sh's; the same build/ folder serves both, so test.sh then builds
# only the rest).
stage build cmake --build build --parallel "${jobs}" --target ridesense_tools
stage static "${mbsim}" static --vehicle configs/vehicle.yaml
stage generate "${mbsim}" generate --vehicle configs/vehicle.yaml --sensors configs/sensors.yaml \
  --scenarios scenarios/paper.yaml --out data/reference --jobs "${jobs}" "${force[@]}"
stage summary "${mbsim}" summary data/reference
mkdir -p results/openloop models
# keep_if_unchanged <file>: <file>.new replaces <file> only if it differs. The model and the
# tunings are deterministic (the same inputs give the same bytes), so an unchanged one keeps its
# modification time, and the stages after it that compare times (scored_ekf_run) skip.
keep_if_unchanged() {
  if cmp -s "$1.new" "$1"; then
    rm -f "$1.new"
    echo "$1: unchanged (its time kept)"
  else
    mv -f "$1.new" "$1"
  fi
}
fit() {
  build/apps/fitmodel fit --vehicle configs/vehicle.yaml --out models/reduced.yaml.new \
    --samples results/fit/samples.csv || { rm -f models/reduced.yaml.new; return 1; }
  keep_if_unchanged models/reduced.yaml
}
stage fit fit
stage openloop bash -c "build/apps/fitmodel openloop --model models/reduced.yaml --vehicle configs/vehicle.yaml \
  --data data/reference --out results/openloop --jobs ${jobs} > results/openloop/stdout.txt"
# tuneq <out> <tuneq flags>: the tuning into <out>.new, then keep_if_unchanged <out>.
tuneq() {
  local out=$1
  shift
  build/apps/tuneq --model models/reduced.yaml --sensors configs/sensors.yaml --data data/reference \
    --jobs "${jobs}" "$@" --out "${out}.new" || { rm -f "${out}.new"; return 1; }
  keep_if_unchanged "${out}"
}
stage tuneq tuneq models/tuning.yaml
stage tuneq-paper tuneq models/tuning_paper.yaml --variant paper
filter_force=()
((${#force[@]})) && filter_force=(--force)
# ekf_run <reference folder> <tuning> <out> <stdout file> [ekf-run flags]: both estimators over a
# dataset.
ekf_run() {
  mkdir -p "$(dirname "$4")"
  build/apps/ekf-run "$1" --model models/reduced.yaml --tuning "$2" --out "$3" --jobs "${jobs}" --quiet \
    "${filter_force[@]}" "${@:5}" > "$4"
}
# scored_ekf_run <reference folder> <tuning> <out> <stdout file> [ekf-run flags]: ekf_run, then
# each estimator folder of <out> scored into its scores.tsv and its estimate files removed
# (evaluate score --remove-estimates: the score file is written, synced and renamed first), as the
# sweeps' --scores-only does: the report reads everything it needs from the score files. The
# caller's (local) arrays add to it: score_flags, more evaluate score flags (--comfort-vehicle: the
# comfort metrics too; --keep <ids>: the estimate files the figures plot stay); keep_ids, those
# ids; score_inputs, more files the scores depend on (the seats' vehicle file). Skipped (without
# --force) while both score files are newer than the tuning, the model, the two tools, those
# inputs and every reference file (fit and tuneq keep the time of an unchanged model or tuning),
# and the kept estimate files are there; a stopped run is still listed (ekf-run's FAILED lines)
# and the others scored.
scored_ekf_run() {
  local ref="$1" tuning="$2" out="$3" status=0 e oldest="" id
  if ((!${#force[@]})); then
    for e in imu imu+deflection; do
      [[ -f "${out}/${e}/scores.tsv" ]] || { oldest=""; break; }
      for id in ${keep_ids[@]+"${keep_ids[@]}"}; do
        [[ -f "${out}/${e}/${id}.h5" ]] || { oldest=""; break 2; }
      done
      [[ -z "${oldest}" || "${out}/${e}/scores.tsv" -ot "${oldest}" ]] && oldest="${out}/${e}/scores.tsv"
    done
    # The reference files, not their folder: mbsim generate touches the folder (its lock) even
    # when it skips every run.
    if [[ -n "${oldest}" && -z "$(find "${tuning}" models/reduced.yaml build/apps/ekf-run build/apps/evaluate \
          ${score_inputs[@]+"${score_inputs[@]}"} -newer "${oldest}" -print -quit)" &&
          -z "$(find "${ref}" -maxdepth 1 -name '*.h5' -newer "${oldest}" -print -quit)" ]]; then
      echo "${out}: its score files are newer than the tuning, the model, the tools and the reference files: skipped"
      return 0
    fi
  fi
  ekf_run "$@" || status=1
  if [[ -d "${out}" ]]; then
    build/apps/evaluate score "${out}" --reference "${ref}" --remove-estimates --jobs "${jobs}" \
      ${score_flags[@]+"${score_flags[@]}"} || status=1
  fi
  return "${status}"
}
# The baseline: Tables 10-11, the consistency table and the comfort section read its score files
# (with the comfort metrics at the seats of configs/vehicle.yaml); the two runs the figures plot
# keep their estimate files (with the smoother's states).
figure_ids=(bump_v10.0_h0.10_l1.00_left pothole_v7.5_h0.05_l1.25_both)
baseline_ekf_run() {
  local keep_ids=("${figure_ids[@]}") score_inputs=(configs/vehicle.yaml)
  local score_flags=(--comfort-vehicle configs/vehicle.yaml --model models/reduced.yaml
    --keep "$(IFS=,; echo "${figure_ids[*]}")")
  scored_ekf_run data/reference models/tuning.yaml results/baseline results/ekf_run_stdout.txt --smoother rts
}
stage ekf-run baseline_ekf_run
stage ekf-run-paper scored_ekf_run data/reference models/tuning_paper.yaml results/paper_estimator/baseline \
  results/paper_estimator/ekf_run_stdout.txt
stage observability bash -c "build/apps/observability --model models/reduced.yaml --data data/reference \
  --out results/observability --jobs ${jobs} > results/observability_stdout.txt"
# The reference with tangential tyre forces (tyre.horizontal): the same 72 scenarios, the same
# sensors; the estimators keep the model and tunings made on the paper's reference (ekf-run
# checks the tuning against the model file, not the reference's vehicle).
tangential() {
  "${mbsim}" generate --vehicle configs/vehicle_tangential.yaml --sensors configs/sensors.yaml \
    --scenarios scenarios/paper.yaml --out data/reference_tangential --jobs "${jobs}" "${force[@]}" \
    && "${mbsim}" summary data/reference_tangential
}
# A sweep job whose filter stopped on some runs (e.g. a perturbed model that diverges) fails, and
# so does ekf-run on the tangential reference; the failed jobs and runs are listed, the others
# finish, and the report lists the runs without an estimate. That is a result (to be fixed, not
# hidden), not a reason to stop the reproduction.
sweep() {
  "$@" || rs_log "${TAG}" "$1: some jobs failed (listed above); the report lists the runs without an estimate"
}
stage generate-tangential tangential
# Both tunings even if the first stops on a run; like a sweep, a stopped run is listed (ekf-run's
# FAILED lines) and left to the report.
ekf_run_tangential() {
  local status=0
  scored_ekf_run data/reference_tangential models/tuning.yaml results/tangential/baseline \
    results/tangential/ekf_run_stdout.txt || status=1
  scored_ekf_run data/reference_tangential models/tuning_paper.yaml results/paper_estimator/tangential/baseline \
    results/paper_estimator/tangential/ekf_run_stdout.txt || status=1
  return "${status}"
}
stage ekf-run-tangential sweep ekf_run_tangential
# 25 sets: p1-p5 are the paper's (set k depends only on the seed and k, so these are the same
# vehicles as with --sets 5), p6-p25 are pooled apart in the report.
stage perturbation sweep ./scripts/sweep_perturbation.sh --sets 25 --scores-only --jobs "${jobs}"
stage noise sweep ./scripts/sweep_noise.sh --scores-only --jobs "${jobs}"
stage tuning sweep ./scripts/sweep_tuning.sh --scores-only --jobs "${jobs}"
# The paper's filter on the paper's 5 sets only (Tables 12-13 of its section); the 20 more are the
# default estimator's robustness statistic. Set k's file does not depend on --sets.
stage perturbation-paper sweep ./scripts/sweep_perturbation.sh --sets 5 --scores-only --tuning models/tuning_paper.yaml \
  --results results/paper_estimator --jobs "${jobs}"
stage noise-paper sweep ./scripts/sweep_noise.sh --scores-only --tuning models/tuning_paper.yaml --results results/paper_estimator \
  --jobs "${jobs}"
# The random-road study (docs/roads.md): 32 ISO 8608 roads of 20 s, with the end-stops on
# (configs/vehicle_endstops.yaml), both estimators and the smoother; the states only
# (--states-only: the random-road and comfort sections read nothing else), scored with the road
# and comfort metrics (seats of configs/vehicle_endstops.yaml) and removed but the run the road
# figures plot.
road_id=iso8608_C_v20.0_s1
random_roads() {
  local keep_ids=("${road_id}") score_inputs=(configs/vehicle_endstops.yaml)
  local score_flags=(--comfort-vehicle configs/vehicle_endstops.yaml --model models/reduced.yaml --keep "${road_id}")
  "${mbsim}" generate --vehicle configs/vehicle_endstops.yaml --sensors configs/sensors.yaml \
    --scenarios scenarios/random.yaml --out data/random --jobs "${jobs}" "${force[@]}" \
    && "${mbsim}" summary data/random > results/random_summary.txt \
    && scored_ekf_run data/random models/tuning.yaml results/random results/random_ekf_run_stdout.txt --smoother rts \
      --states-only
}
stage random-roads sweep random_roads
# The foreign-car study (docs/logs.md, issue 14): export-log's logs of a car with the IMU off the
# CG, biased, at 100 Hz with 2 % dropped, of the 72 runs (each effect also alone), the perturbed
# models and the random roads; ekf-run --log on them, scored against the reference files.
stage foreign-car sweep bash -c "./scripts/foreign_car_study.sh data/reference results/baseline results/foreign \
  > results/foreign_stdout.txt"
mkdir -p results/figures
plot() {
  /usr/bin/python3 scripts/plot_run.py "data/reference/$1.h5" -o "results/figures/$1.png"
}
stage figures bash -c "$(declare -f plot); plot bump_v10.0_h0.10_l1.00_left && plot pothole_v7.5_h0.05_l1.25_both \
  && /usr/bin/python3 scripts/plot_fit.py results/fit/samples.csv -o results/figures \
  && /usr/bin/python3 scripts/plot_openloop.py data/reference/bump_v10.0_h0.10_l1.00_left.h5 \
     results/openloop/bump_v10.0_h0.10_l1.00_left.h5 -o results/figures/openloop_bump_v10.0_h0.10_l1.00_left.png"
# Last, so that its timing block holds every stage before it (and its own time as "evaluate").
echo
echo "== evaluate: build/apps/evaluate report --timing ${timing}"
build/apps/evaluate report --results results --reference data/reference --timing "${timing}" --out results \
  > /dev/null
if [[ -x scripts/plot_sensitivity.py || -f scripts/plot_sensitivity.py ]]; then
  /usr/bin/python3 scripts/plot_sensitivity.py results -o results/figures || rs_log "${TAG}" "plot_sensitivity.py failed (figures only)"
fi
if [[ -f scripts/plot_estimates.py ]]; then
  for id in "${figure_ids[@]}"; do
    /usr/bin/python3 scripts/plot_estimates.py "data/reference/${id}.h5" "results/baseline/imu/${id}.h5" \
      "results/baseline/imu+deflection/${id}.h5" -o "results/figures/estimates_${id}.png" \
      || rs_log "${TAG}" "plot_estimates.py failed on ${id} (figures only)"
  done
fi
# The comfort figure (docs/comfort.md): weighted vertical acceleration spectrum and running r.m.s.
# at the driver's seat, truth beside the four estimators, on the asymmetric 10 cm bump.
comfort_id=bump_v10.0_h0.10_l1.00_left
series_dir="$(mktemp -d)"
if build/apps/evaluate comfort "results/baseline/imu/${comfort_id}.h5" "results/baseline/imu+deflection/${comfort_id}.h5" \
    --reference data/reference --series-dir "${series_dir}" > /dev/null; then
  /usr/bin/python3 scripts/plot_comfort.py "${series_dir}/${comfort_id}.imu.csv" "${series_dir}/${comfort_id}.imu+rts.csv" \
    "${series_dir}/${comfort_id}.imu+deflection.csv" "${series_dir}/${comfort_id}.imu+deflection+rts.csv" \
    -o "results/figures/comfort_${comfort_id}.png" || rs_log "${TAG}" "plot_comfort.py failed (figures only)"
else
  rs_log "${TAG}" "evaluate comfort --series-dir failed (figures only)"
fi
rm -rf "${series_dir}"
# The random-road figures (docs/roads.md): road PSD against the truth, with the ISO 8608 bands, and
# contact height against time, on the class-C road at 20 m/s (road_id, kept by random_roads).
if [[ -f "data/random/${road_id}.h5" && -f "results/random/imu+deflection/${road_id}.h5" ]]; then
  /usr/bin/python3 scripts/plot_road_psd.py "data/random/${road_id}.h5" "results/random/imu/${road_id}.h5" \
    "results/random/imu+deflection/${road_id}.h5" -o "results/figures/road_psd_${road_id}.png" \
    || rs_log "${TAG}" "plot_road_psd.py failed (figures only)"
  /usr/bin/python3 scripts/plot_road_time.py "data/random/${road_id}.h5" \
    "results/random/imu+deflection/${road_id}.h5" -o "results/figures/road_time_${road_id}.png" \
    || rs_log "${TAG}" "plot_road_time.py failed (figures only)"
fi
echo
cat results/report.md
echo
for extra in results/foreign/summary.md; do
  if [[ -f ${extra} ]]; then
    cat "${extra}"
    echo
  fi
done
echo "${TAG}: stage wall times (${jobs} jobs):"
for i in "${!names[@]}"; do
  printf '  %-20s %12s\n' "${names[i]}" "$(rs_format_us "${times[i]}")"
done
printf '  %-20s %12s\n' total "$(rs_format_us "$(($(rs_now_us) - t_all))")"
