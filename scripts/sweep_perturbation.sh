#!/usr/bin/env bash
# Parameter-perturbation sweep (paper section 5.2, Tables 12-13). What it does, what it writes
# and its options: usage() below (scripts/sweep_perturbation.sh --help prints it).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
# shellcheck source-path=SCRIPTDIR source=lib/sweep.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/sweep.sh"
readonly TAG=sweep_perturbation.sh

usage() {
  rs_sweep_help "--sets N        perturbed vehicles (default 5)" \
    "--seed S        seed of the perturbations (default 2026)" \
    "--vehicle FILE  nominal vehicle (default configs/vehicle.yaml)" <<'EOF'
Parameter-perturbation sweep (paper section 5.2, Tables 12-13): 5 seeded perturbed vehicles
(masses and inertias x U(0.9, 1.1), stiffness and damping x U(0.85, 1.15), hardpoints
+ N(0, 0.01 m); `mbsim perturb`), the estimator's reduced model re-fitted from each
(`fitmodel fit`) and both estimators run with it against the NOMINAL reference data, with the
nominal tuning (the filter designer tuned on the model they believed in; --tuning another).

  scripts/sweep_perturbation.sh [--sets N] [--seed S] [options]

Writes <models>/perturbed/vehicle_p<k>.yaml, <models>/perturbed/reduced_p<k>.yaml and
<results>/perturbation/p<k>/<estimator>/<id>.h5 (states only); `evaluate report` pools the
runs of p1-p5 into Tables 12-13 (RMSE relative to the steady state) and those of p6 and up
apart. Set k depends only on the seed and k, so --sets 25 (reproduce.sh) keeps p1-p5 as with
--sets 5. One job per set, run by GNU parallel with --joblog/--resume; job list
<results>/sweeps/perturbation/jobs.txt.
EOF
}

sets=5
seed=2026
vehicle=configs/vehicle.yaml
args=()
while (($# > 0)); do
  case "$1" in
    --sets) rs_need_value "${TAG}" "$1" $#; sets="$2"; shift ;;
    --seed) rs_need_value "${TAG}" "$1" $#; seed="$2"; shift ;;
    --vehicle) rs_need_value "${TAG}" "$1" $#; vehicle="$2"; shift ;;
    *) args+=("$1") ;;
  esac
  shift
done
if ! rs_sweep_parse_args "${TAG}" "${args[@]+"${args[@]}"}"; then
  usage
  exit 0
fi
rs_require_positive_int "${TAG}" --sets "${sets}"
[[ "${seed}" =~ ^[0-9]+$ ]] || rs_usage_die "${TAG}" "--seed expects a non-negative integer, got '${seed}'"
cd "$(rs_repo_root)"

pdir="${rs_sweep_models}/perturbed"
rs_sweep_require "${TAG}" "${rs_sweep_bin}/mbsim" "${rs_sweep_bin}/fitmodel" "${rs_sweep_bin}/ekf-run" \
  "${vehicle}" "${rs_sweep_data}" "${rs_sweep_tuning}"
# The perturbed vehicles, before the job list so that a vehicle mbsim rejects leaves no sweep
# folder behind. Deterministic for a seed, so regenerating them on a resume is harmless.
if ((!rs_sweep_list_only)); then
  "${rs_sweep_bin}/mbsim" perturb --vehicle "${vehicle}" --seed "${seed}" --sets "${sets}" --out-dir "${pdir}" >&2
fi
# What every job reads (remote mode copies it to each host; configs/paper_tables.yaml is ekf-run's
# default --paper); each job also reads its vehicle and returns its model and estimates.
rs_sweep_inputs "${rs_sweep_bin}/fitmodel" "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_tuning}" \
  configs/paper_tables.yaml
perturbation_jobs() {
  local k
  for ((k = 1; k <= sets; ++k)); do
    rs_sweep_files --transfer "${pdir}/vehicle_p${k}.yaml" \
      --return "${pdir}/reduced_p${k}.yaml" --return "${rs_sweep_results}/perturbation/p${k}"
    # --samples '': no fit samples CSV; its default path (results/fit/samples.csv) is one file for
    # every job, and two jobs writing it at once collide on its temporary name.
    rs_sweep_print_job "${rs_sweep_results}/perturbation/p${k}" "$(
      printf '%q fit --vehicle %q --out %q --samples "" && ' "${rs_sweep_bin}/fitmodel" \
        "${pdir}/vehicle_p${k}.yaml" "${pdir}/reduced_p${k}.yaml"
      printf '%q %q --model %q --tuning %q --allow-model-mismatch --out %q --states-only --jobs 1 --quiet' \
        "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${pdir}/reduced_p${k}.yaml" \
        "${rs_sweep_tuning}" "${rs_sweep_results}/perturbation/p${k}")"
  done
}
rs_sweep_write_jobs perturbation perturbation_jobs
rs_sweep_run "${TAG}" perturbation "${rs_sweep_jobs_file}"
