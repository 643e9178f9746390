#!/usr/bin/env bash
# Filter-tuning sweep (paper section 5.3, Figs. 16-18). What it does, what it writes and its
# options: usage() below (scripts/sweep_tuning.sh --help prints it).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
# shellcheck source-path=SCRIPTDIR source=lib/sweep.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/sweep.sh"
readonly TAG=sweep_tuning.sh

usage() {
  rs_sweep_help "--estimator E   imu (default), imu+deflection or both" <<'EOF'
Filter-tuning sweep (paper section 5.3, Figs. 16-18): the estimator re-run with one tuning
entry changed at a time, every other entry as tuneq left it:
  contact_rate_variance  sigma^2(zr_dot), Q of the contact-point rates [m^2/s^2]  (Figs. 16-17)
  zr_variance            R of the contact-height dummies [m^2]                    (Fig. 18)
  zcg_variance           R of the z_CG dummy [m^2]

  scripts/sweep_tuning.sh [--estimator imu|imu+deflection|both] [options]

Writes <results>/tuning/<entry>-<value>/<estimator>/<id>.h5 (states only); `evaluate report`
tabulates the mean RMSE per setting (tables/tuning_sensitivity.csv) and
scripts/plot_sensitivity.py draws it. Estimator 1 by default, as in the paper. GNU parallel with
--joblog/--resume; job list <results>/sweeps/tuning/jobs.txt (docs/sweeps.md).
EOF
}

estimator=imu
args=()
while (($# > 0)); do
  case "$1" in
    --estimator) rs_need_value "${TAG}" "$1" $#; estimator="$2"; shift ;;
    *) args+=("$1") ;;
  esac
  shift
done
if ! rs_sweep_parse_args "${TAG}" "${args[@]+"${args[@]}"}"; then
  usage
  exit 0
fi
case "${estimator}" in
  imu | imu+deflection | both) ;;
  *) rs_usage_die "${TAG}" "--estimator expects imu, imu+deflection or both, got '${estimator}'" ;;
esac
cd "$(rs_repo_root)"

# The values tried (the tuned ones lie inside each range: docs/sweeps.md).
contact_rate_values=(1e-3 1e-2 1e-1 1e0 1e1)
zr_values=(1e-5 1e-4 1e-3 1e-2)
zcg_values=(1e-6 1e-4 1e-2)

rs_sweep_require "${TAG}" "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_models}/reduced.yaml" \
  "${rs_sweep_tuning}"
# What every job reads (remote mode copies it to each host; configs/paper_tables.yaml is ekf-run's
# default --paper).
rs_sweep_inputs "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_models}/reduced.yaml" \
  "${rs_sweep_tuning}" configs/paper_tables.yaml
job() {  # <option> <entry> <value>
  rs_sweep_files --return "${rs_sweep_results}/tuning/$2-$3"
  rs_sweep_print_job "${rs_sweep_results}/tuning/$2-$3" "$(
    printf '%q %q --model %q --tuning %q --estimator %s --%s %s --out %q --states-only --jobs 1 --quiet' \
      "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_models}/reduced.yaml" \
      "${rs_sweep_tuning}" "${estimator}" "$1" "$3" "${rs_sweep_results}/tuning/$2-$3")"
}
tuning_jobs() {
  local v
  for v in "${contact_rate_values[@]}"; do job contact-rate-variance contact_rate_variance "${v}"; done
  for v in "${zr_values[@]}"; do job zr-variance zr_variance "${v}"; done
  for v in "${zcg_values[@]}"; do job zcg-variance zcg_variance "${v}"; done
}
rs_sweep_write_jobs tuning tuning_jobs
rs_sweep_run "${TAG}" tuning "${rs_sweep_jobs_file}"
