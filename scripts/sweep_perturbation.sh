#!/usr/bin/env bash
# Parameter-perturbation sweep (paper section 5.2, Tables 12-13): 5 seeded perturbed vehicles
# (masses and inertias x U(0.9, 1.1), stiffness and damping x U(0.85, 1.15), hardpoints
# + N(0, 0.01 m); `mbsim perturb`), the estimator's reduced model re-fitted from each
# (`fitmodel fit`) and both estimators run with it against the NOMINAL reference data, with the
# nominal tuning (the filter designer tuned on the model they believed in).
#
#   scripts/sweep_perturbation.sh [--sets N] [--seed S] [options]
#
# Writes <models>/perturbed/vehicle_p<k>.yaml, <models>/perturbed/reduced_p<k>.yaml and
# <results>/perturbation/p<k>/<estimator>/<id>.h5 (states only); `evaluate report` pools the
# runs of all sets into Tables 12-13 (RMSE relative to the steady state). One job per set, run by
# GNU parallel with --joblog/--resume; job list <results>/sweeps/perturbation/jobs.txt.
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
# shellcheck source-path=SCRIPTDIR source=lib/sweep.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/sweep.sh"
readonly TAG=sweep_perturbation.sh

sets=5
seed=2026
vehicle=configs/vehicle.yaml
args=()
while (($# > 0)); do
  case "$1" in
    --sets) (($# >= 2)) || rs_die "${TAG}" "--sets needs a value"; sets="$2"; shift ;;
    --seed) (($# >= 2)) || rs_die "${TAG}" "--seed needs a value"; seed="$2"; shift ;;
    --vehicle) (($# >= 2)) || rs_die "${TAG}" "--vehicle needs a value"; vehicle="$2"; shift ;;
    *) args+=("$1") ;;
  esac
  shift
done
rs_is_positive_int "${sets}" || rs_die "${TAG}" "--sets expects a positive integer, got '${sets}'"
[[ "${seed}" =~ ^[0-9]+$ ]] || rs_die "${TAG}" "--seed expects a non-negative integer, got '${seed}'"
if ! rs_sweep_parse_args "${TAG}" "${args[@]+"${args[@]}"}"; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  echo "options:"
  echo "  --sets N        perturbed vehicles (default 5)"
  echo "  --seed S        seed of the perturbations (default 2026)"
  echo "  --vehicle FILE  nominal vehicle (default configs/vehicle.yaml)"
  rs_sweep_usage
  exit 0
fi
cd "$(rs_repo_root)"

pdir="${rs_sweep_models}/perturbed"
jobs_file="${rs_sweep_results}/sweeps/perturbation/jobs.txt"
mkdir -p "$(dirname "${jobs_file}")"
{
  for ((k = 1; k <= sets; ++k)); do
    printf '%q fit --vehicle %q --out %q && ' "${rs_sweep_bin}/fitmodel" "${pdir}/vehicle_p${k}.yaml" \
      "${pdir}/reduced_p${k}.yaml"
    printf '%q %q --model %q --tuning %q --allow-model-mismatch --out %q --states-only --jobs 1 --quiet\n' \
      "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${pdir}/reduced_p${k}.yaml" \
      "${rs_sweep_models}/tuning.yaml" "${rs_sweep_results}/perturbation/p${k}"
  done
} > "${jobs_file}.tmp" && mv -f "${jobs_file}.tmp" "${jobs_file}"

if ((rs_sweep_list_only)); then cat "${jobs_file}"; exit 0; fi
rs_sweep_require "${TAG}" "${rs_sweep_bin}/mbsim" "${rs_sweep_bin}/fitmodel" "${rs_sweep_bin}/ekf-run" \
  "${vehicle}" "${rs_sweep_data}" "${rs_sweep_models}/tuning.yaml"
# The perturbed vehicles: deterministic for a seed, so regenerating them on a resume is harmless.
"${rs_sweep_bin}/mbsim" perturb --vehicle "${vehicle}" --seed "${seed}" --sets "${sets}" --out-dir "${pdir}" >&2
rs_sweep_run "${TAG}" perturbation "${jobs_file}"
