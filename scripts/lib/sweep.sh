# shellcheck shell=bash disable=SC2034  # the rs_sweep_ globals are read by the sweep scripts
# Shared driver of the sweep scripts (scripts/sweep_*.sh). Source it after lib/common.sh.
#
# A sweep is a list of independent shell commands, one per line, written to
#   <results>/sweeps/<name>/jobs.txt
# and run by GNU parallel with --joblog <results>/sweeps/<name>/joblog --resume, so that an
# interrupted sweep skips the jobs that already finished. Each job writes its log to
#   <results>/sweeps/<name>/logs/<job number>.log
# The same jobs.txt runs on a cluster (docs/sweeps.md):
#   parallel --sshloginfile nodes.txt --joblog joblog --resume < jobs.txt
#   sbatch --array=1-$(wc -l < jobs.txt) --wrap 'sed -n "${SLURM_ARRAY_TASK_ID}p" jobs.txt | bash'
#
# Functions are prefixed rs_sweep_.

# Options every sweep script takes; the parsed values land in these globals.
rs_sweep_jobs="$(rs_nproc)"
rs_sweep_results=results
rs_sweep_data=data/reference
rs_sweep_models=models
rs_sweep_tuning=""  # empty: <models>/tuning.yaml (set by rs_sweep_parse_args)
rs_sweep_bin=build/apps
rs_sweep_list_only=0
rs_sweep_retry_failed=0
rs_sweep_jobs_file=""  # set by rs_sweep_write_jobs

rs_sweep_usage() {
  cat <<EOF
  --jobs N        jobs run at once by GNU parallel (default: nproc = ${rs_sweep_jobs})
  --results DIR   results folder (default: results)
  --data DIR      reference dataset (default: data/reference)
  --models DIR    folder of reduced.yaml and tuning.yaml (default: models)
  --tuning FILE   tuning file of the estimators (default: <models>/tuning.yaml; e.g.
                  models/tuning_paper.yaml with --results results/paper_estimator)
  --bin DIR       folder of the ridesense executables (default: build/apps)
  --list          print the job list and exit (nothing is run)
  --retry-failed  run again the jobs the joblog records as failed
  -h, --help      this help
EOF
}

# rs_sweep_help [option line...] <<'EOF' ... EOF: the help of a sweep script: its description
# (the heredoc on stdin), its own options, then the common ones.
rs_sweep_help() {
  cat
  echo "options:"
  (($# == 0)) || printf '  %s\n' "$@"
  rs_sweep_usage
}

# rs_sweep_parse_args <tag> "$@": parses the common options; a bad one is a usage error (exit 2).
# Returns 2 for --help (the caller prints its help).
rs_sweep_parse_args() {
  local tag="$1"
  shift
  while (($# > 0)); do
    case "$1" in
      --jobs) rs_need_value "${tag}" "$1" $#; rs_sweep_jobs="$2"; shift ;;
      --results) rs_need_value "${tag}" "$1" $#; rs_sweep_results="$2"; shift ;;
      --data) rs_need_value "${tag}" "$1" $#; rs_sweep_data="$2"; shift ;;
      --models) rs_need_value "${tag}" "$1" $#; rs_sweep_models="$2"; shift ;;
      --tuning) rs_need_value "${tag}" "$1" $#; rs_sweep_tuning="$2"; shift ;;
      --bin) rs_need_value "${tag}" "$1" $#; rs_sweep_bin="$2"; shift ;;
      --list) rs_sweep_list_only=1 ;;
      --retry-failed) rs_sweep_retry_failed=1 ;;
      -h | --help) return 2 ;;
      *) rs_usage_die "${tag}" "unknown argument '$1'" ;;
    esac
    shift
  done
  rs_require_positive_int "${tag}" --jobs "${rs_sweep_jobs}"
  [[ -n "${rs_sweep_tuning}" ]] || rs_sweep_tuning="${rs_sweep_models}/tuning.yaml"
  return 0
}

# rs_sweep_require <tag> <file or folder>...: each must exist (the inputs of the sweep), else
# exit 2 naming it. Call it before anything is written. With --list nothing is checked (the job
# list may name a cluster's paths).
rs_sweep_require() {
  local tag="$1" p
  shift
  ((rs_sweep_list_only)) && return 0
  for p in "$@"; do
    [[ -e "${p}" ]] || rs_bad_input_die "${tag}" "${p}: missing (run scripts/reproduce.sh, or pass --data/--models/--bin)"
  done
}

# rs_sweep_write_jobs <name> <function>: writes what <function> prints, one job a line, to the job
# list <results>/sweeps/<name>/jobs.txt (through a .tmp and a rename) and sets rs_sweep_jobs_file.
# With --list it then prints the list and exits 0.
rs_sweep_write_jobs() {
  local name="$1" generate="$2"
  rs_sweep_jobs_file="${rs_sweep_results}/sweeps/${name}/jobs.txt"
  mkdir -p "$(dirname "${rs_sweep_jobs_file}")"
  "${generate}" > "${rs_sweep_jobs_file}.tmp"
  mv -f "${rs_sweep_jobs_file}.tmp" "${rs_sweep_jobs_file}"
  if ((rs_sweep_list_only)); then
    cat "${rs_sweep_jobs_file}"
    exit 0
  fi
}

# rs_sweep_run <tag> <name> <jobs file>: runs the job list with GNU parallel (resuming), then
# lists the failed jobs. Returns 0 if every job succeeded, 1 otherwise.
#
# The joblog belongs to one job list: if jobs.txt changed since the joblog was written (other
# settings), the old joblog is moved aside and every job runs.
rs_sweep_run() {
  local tag="$1" name="$2" jobs_file="$3"
  local dir="${rs_sweep_results}/sweeps/${name}"
  local joblog="${dir}/joblog" stamp="${dir}/jobs.sha256"
  command -v parallel >/dev/null || rs_die "${tag}" "GNU parallel is not installed (scripts/install_deps.sh installs it)"
  mkdir -p "${dir}/logs"
  local sum
  sum="$(sha256sum "${jobs_file}" | cut -d' ' -f1)"
  if [[ -f "${joblog}" && "$(cat "${stamp}" 2>/dev/null)" != "${sum}" ]]; then
    rs_log "${tag}" "the job list changed: ${joblog} moved to ${joblog}.old, every job runs"
    mv -f "${joblog}" "${joblog}.old"
  fi
  printf '%s\n' "${sum}" > "${stamp}"
  local resume=(--resume)
  ((rs_sweep_retry_failed)) && resume=(--resume-failed)
  local total done_before
  total="$(grep -c . "${jobs_file}")"
  done_before="$(rs_sweep_finished "${joblog}")"
  rs_log "${tag}" "${total} jobs (${done_before} already finished), ${rs_sweep_jobs} at once; joblog ${joblog}"
  local status=0
  parallel --jobs "${rs_sweep_jobs}" --joblog "${joblog}" "${resume[@]}" \
    "bash -c {} > ${dir}/logs/{#}.log 2>&1" :::: "${jobs_file}" || status=$?
  local failed
  failed="$(rs_sweep_failed "${joblog}")"
  if [[ -n "${failed}" ]]; then
    rs_log "${tag}" "failed jobs (number, exit status, command; logs in ${dir}/logs/<number>.log):"
    printf '%s\n' "${failed}" >&2
    rs_log "${tag}" "the other jobs finished; rerun with --retry-failed after fixing the cause"
    return 1
  fi
  ((status == 0)) || { rs_log "${tag}" "GNU parallel exited with ${status}"; return 1; }
  rs_log "${tag}" "all ${total} jobs finished"
  return 0
}

# rs_sweep_finished <joblog>: number of jobs whose last joblog entry has exit status 0.
rs_sweep_finished() {
  [[ -f "$1" ]] || { echo 0; return; }
  awk -F'\t' 'NR > 1 { last[$1] = $7 } END { n = 0; for (s in last) if (last[s] == 0) ++n; print n }' "$1"
}

# rs_sweep_failed <joblog>: "<seq> <exit> <command>" for each job whose last entry failed.
rs_sweep_failed() {
  [[ -f "$1" ]] || return 0
  awk -F'\t' 'NR > 1 { last[$1] = $7; sig[$1] = $8; cmd[$1] = $9 }
              END { for (s in last) if (last[s] != 0 || sig[s] != 0) printf "  %s exit %s signal %s: %s\n", s, last[s], sig[s], cmd[s] }' "$1" | sort -n
}
