#!/usr/bin/env bash
# Sensor-noise sweep (paper section 5.4, Tables 14-16). What it does, what it writes and its
# options: usage() below (scripts/sweep_noise.sh --help prints it).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
# shellcheck source-path=SCRIPTDIR source=lib/sweep.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/sweep.sh"
readonly TAG=sweep_noise.sh

usage() {
  # shellcheck disable=SC2119  # no options of its own: only the common ones
  rs_sweep_help <<'EOF'
Sensor-noise sweep (paper section 5.4, Tables 14-16): both estimators with 0.5 and 0.25 of the
IMU noise, estimator 2 with 0.5 and 0.25 of the deflection noise. ekf-run regenerates the
measured signals from the clean ones with the scaled noise and scales R to match.

  scripts/sweep_noise.sh [options]

Writes <results>/noise/<imu|deflection>-<scale>/<estimator>/<id>.h5 (states only), then
`evaluate report` puts them in Tables 14-16. Six jobs, run by GNU parallel with --joblog and
--resume: an interrupted sweep skips the jobs that finished (and ekf-run inside a job skips
the runs that finished). The job list is <results>/sweeps/noise/jobs.txt (docs/sweeps.md).
EOF
}

if ! rs_sweep_parse_args "${TAG}" "$@"; then
  usage
  exit 0
fi
cd "$(rs_repo_root)"

rs_sweep_require "${TAG}" "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_models}/reduced.yaml" \
  "${rs_sweep_tuning}"
# What every job reads (remote mode copies it to each host; configs/paper_tables.yaml is ekf-run's
# default --paper).
rs_sweep_inputs "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_models}/reduced.yaml" \
  "${rs_sweep_tuning}" configs/paper_tables.yaml
noise_jobs() {
  local kind scale est estimators
  for kind in imu deflection; do
    for scale in 0.5 0.25; do
      if [[ ${kind} == imu ]]; then estimators=(imu imu+deflection); else estimators=(imu+deflection); fi
      for est in "${estimators[@]}"; do
        # Two jobs share each --out folder: each returns its estimator's folder only.
        rs_sweep_files --return "${rs_sweep_results}/noise/${kind}-${scale}/${est}"
        rs_sweep_print_job "${rs_sweep_results}/noise/${kind}-${scale}/${est}" "$(
          printf '%q %q --model %q --tuning %q --estimator %s --%s-noise-scale %s --out %q --states-only --jobs 1 --quiet' \
            "${rs_sweep_bin}/ekf-run" "${rs_sweep_data}" "${rs_sweep_models}/reduced.yaml" \
            "${rs_sweep_tuning}" "${est}" "${kind}" "${scale}" \
            "${rs_sweep_results}/noise/${kind}-${scale}")"
      done
    done
  done
}
rs_sweep_write_jobs noise noise_jobs
rs_sweep_run "${TAG}" noise "${rs_sweep_jobs_file}"
