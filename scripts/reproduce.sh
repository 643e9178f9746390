#!/usr/bin/env bash
# Reproduce the paper's pipeline on the shipped defaults, from a fresh Debian 12 machine:
# install what is missing, build, and run every stage that exists so far.
#
#   scripts/reproduce.sh [--jobs N] [--force]
#
# Stages (implemented so far; the later issues add fitmodel, tuneq, ekf-run, evaluate):
#   1. deps      scripts/install_deps.sh (apt-get, only what is missing)
#   2. build     Release build in build/
#   3. static    mbsim static: the static equilibrium of the paper's vehicle
#   4. generate  mbsim generate: the 72-run reference dataset of paper Table 4 in data/reference
#   5. summary   mbsim summary: every file checked, per-run figures
#   6. figures   scripts/plot_run.py on two runs into results/figures
# Complete, up-to-date dataset files are skipped, so a second run only redoes what changed
# (--force regenerates everything). Prints the wall time of each stage at the end.
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
readonly TAG=reproduce.sh

jobs="$(rs_nproc)"
force=()
while (($# > 0)); do
  case "$1" in
    --jobs) (($# >= 2)) || rs_die "${TAG}" "--jobs needs a value"; jobs="$2"; shift ;;
    --jobs=*) jobs="${1#--jobs=}" ;;
    --force) force=(--force) ;;
    -h | --help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) rs_die "${TAG}" "unknown argument '$1' (see --help)" ;;
  esac
  shift
done
rs_is_positive_int "${jobs}" || rs_die "${TAG}" "--jobs expects a positive integer, got '${jobs}'"

root="$(rs_repo_root)"
cd "${root}"
mbsim=build/apps/mbsim

names=() ; times=()
t_all="$(rs_now_us)"
stage() {
  local name="$1" start
  shift
  echo
  echo "== ${name}: $*"
  start="$(rs_now_us)"
  "$@"
  names+=("${name}")
  times+=("$(($(rs_now_us) - start))")
}

stage deps ./scripts/install_deps.sh
stage configure cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
stage build cmake --build build --parallel "${jobs}"
stage static "${mbsim}" static --vehicle configs/vehicle.yaml
stage generate "${mbsim}" generate --vehicle configs/vehicle.yaml --sensors configs/sensors.yaml \
  --scenarios scenarios/paper.yaml --out data/reference --jobs "${jobs}" "${force[@]}"
stage summary "${mbsim}" summary data/reference
mkdir -p results/figures
plot() {
  /usr/bin/python3 scripts/plot_run.py "data/reference/$1.h5" -o "results/figures/$1.png"
}
stage figures bash -c "$(declare -f plot); plot bump_v10.0_h0.10_l1.00_left && plot pothole_v7.5_h0.05_l1.25_both"

echo
echo "${TAG}: stage wall times (${jobs} jobs):"
for i in "${!names[@]}"; do
  printf '  %-10s %12s\n' "${names[i]}" "$(rs_format_us "${times[i]}")"
done
printf '  %-10s %12s\n' total "$(rs_format_us "$(($(rs_now_us) - t_all))")"
