# shellcheck shell=bash disable=SC2034  # the rs_sweep_ globals are read by the sweep scripts
# Shared driver of the sweep scripts (scripts/sweep_*.sh). Source it after lib/common.sh.
#
# A sweep is a list of independent shell commands, one per line, written to
#   <results>/sweeps/<name>/jobs.txt
# and run by GNU parallel with --joblog <results>/sweeps/<name>/joblog --resume, so that an
# interrupted sweep skips the jobs that already finished. Each job writes its log to
#   <results>/sweeps/<name>/logs/<job number>.log
# The same jobs.txt runs on a cluster (docs/sweeps.md):
#   sbatch --array=1-$(wc -l < jobs.txt) --wrap 'sed -n "${SLURM_ARRAY_TASK_ID}p" jobs.txt | bash'
# and, without a shared file system, on GNU parallel's remote mode (--remote <sshloginfile>): each
# job also names the files it needs and the files it makes (rs_sweep_files, rs_sweep_inputs), in
#   <results>/sweeps/<name>/remote.tsv
# (the job, then its files to transfer, then its files to return, tab-separated), from which
# rs_sweep_run builds parallel's --basefile, --transferfile and --return.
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
rs_sweep_scores_only=0  # --scores-only: each job scores its folder and deletes its estimate files
rs_sweep_jobs_file=""  # set by rs_sweep_write_jobs
rs_sweep_jobs_given=0  # 1 if --jobs was given (remote mode: slots on every host, else N/host)
rs_sweep_remote=""     # --remote: GNU parallel's sshloginfile; empty: local mode
rs_sweep_ssh=""        # --ssh: the ssh command (parallel --ssh); empty: ssh
rs_sweep_remote_workdir=""  # --remote-workdir; empty: ridesense-sweeps/<name>-<hash> (rs_sweep_run)
# Remote mode, filled by the sweep script: the inputs every job reads (rs_sweep_inputs) and, job
# by job in the order of the job list, the files each one reads and writes (rs_sweep_files).
rs_sweep_input_files=()
rs_sweep_job_files=()  # one entry a job: a tab before each of its transfers, then its returns
rs_sweep_n_transfer=0  # files to transfer of every job
rs_sweep_n_return=0    # files to return of every job
rs_sweep_returns_missing=0  # set by rs_sweep_run_remote: a finished job's results did not come back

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
  --scores-only   each job, after ekf-run, scores its folder (evaluate score: the per-run
                  errors the report reads, into <estimator folder>/scores.tsv) and deletes its
                  estimate files: 48 kB a folder of 72 runs instead of 66 MB. evaluate report
                  gives the same tables. Without it the estimates stay (docs/sweeps.md)
  --remote FILE   run the jobs on the hosts of FILE (GNU parallel's --sshloginfile: one
                  sshlogin a line, e.g. "4/node01" for 4 jobs there) without a shared file
                  system: parallel copies each job's inputs there and brings its results and
                  log back (docs/sweeps.md, "Remote mode"). Every path must then be relative
                  to the repository root; --jobs N is then the jobs on every host (default: the
                  N/ of each line, else the host's CPU threads)
  --ssh CMD       with --remote: the ssh command (parallel --ssh; default ssh)
  --remote-workdir DIR
                  with --remote: the folder on each host (relative to the login folder, or
                  absolute) that holds the sweep's work folder <sweep>-<hash of this host and
                  the results folder> (default ridesense-sweeps); the work folder is removed at
                  the end of a run that was not interrupted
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
      --jobs) rs_need_value "${tag}" "$1" $#; rs_sweep_jobs="$2"; rs_sweep_jobs_given=1; shift ;;
      --results) rs_need_value "${tag}" "$1" $#; rs_sweep_results="$2"; shift ;;
      --data) rs_need_value "${tag}" "$1" $#; rs_sweep_data="$2"; shift ;;
      --models) rs_need_value "${tag}" "$1" $#; rs_sweep_models="$2"; shift ;;
      --tuning) rs_need_value "${tag}" "$1" $#; rs_sweep_tuning="$2"; shift ;;
      --bin) rs_need_value "${tag}" "$1" $#; rs_sweep_bin="$2"; shift ;;
      --list) rs_sweep_list_only=1 ;;
      --retry-failed) rs_sweep_retry_failed=1 ;;
      --scores-only) rs_sweep_scores_only=1 ;;
      --remote) rs_need_value "${tag}" "$1" $#; rs_sweep_remote="$2"; shift ;;
      --ssh) rs_need_value "${tag}" "$1" $#; rs_sweep_ssh="$2"; shift ;;
      --remote-workdir) rs_need_value "${tag}" "$1" $#; rs_sweep_remote_workdir="$2"; shift ;;
      -h | --help) return 2 ;;
      *) rs_usage_die "${tag}" "unknown argument '$1'" ;;
    esac
    shift
  done
  rs_require_positive_int "${tag}" --jobs "${rs_sweep_jobs}"
  [[ -n "${rs_sweep_tuning}" ]] || rs_sweep_tuning="${rs_sweep_models}/tuning.yaml"
  rs_sweep_check_remote_args "${tag}"
  return 0
}

# rs_sweep_check_remote_args <tag>: the remote-mode options together: --ssh and --remote-workdir
# only with --remote; with it, the sshloginfile names a host and every path option is relative.
rs_sweep_check_remote_args() {
  local tag="$1"
  if [[ -z "${rs_sweep_remote}" ]]; then
    [[ -z "${rs_sweep_ssh}" ]] || rs_usage_die "${tag}" "--ssh '${rs_sweep_ssh}' needs --remote"
    [[ -z "${rs_sweep_remote_workdir}" ]] || rs_usage_die "${tag}" "--remote-workdir '${rs_sweep_remote_workdir}' needs --remote"
    return 0
  fi
  [[ "${rs_sweep_remote_workdir}" != *..* ]] || rs_usage_die "${tag}" "--remote-workdir expects a folder without '..', got '${rs_sweep_remote_workdir}'"
  rs_sweep_require_relative "${tag}" --results "${rs_sweep_results}"
  rs_sweep_require_relative "${tag}" --data "${rs_sweep_data}"
  rs_sweep_require_relative "${tag}" --models "${rs_sweep_models}"
  rs_sweep_require_relative "${tag}" --tuning "${rs_sweep_tuning}"
  rs_sweep_require_relative "${tag}" --bin "${rs_sweep_bin}"
  ((rs_sweep_list_only)) && return 0
  # Relative to the repository root, as every path of the sweeps (they cd there).
  local file="${rs_sweep_remote}"
  [[ "${file}" == /* ]] || file="$(rs_repo_root)/${file}"
  [[ -f "${file}" && -r "${file}" ]] \
    || rs_bad_input_die "${tag}" "--remote ${rs_sweep_remote}: missing (expected GNU parallel's sshloginfile: one sshlogin a line, e.g. 4/node01)"
  grep -qv -e '^[[:space:]]*$' -e '^[[:space:]]*#' "${file}" \
    || rs_bad_input_die "${tag}" "--remote ${rs_sweep_remote}: no host in the file (expected one sshlogin a line, e.g. 4/node01)"
}

# rs_sweep_require_relative <tag> <flag> <path>: in remote mode a path must be relative to the
# repository root and stay inside it (no '..'): the jobs run in a work folder on each host, where
# parallel puts the transferred files at the same relative paths. A usage error otherwise.
rs_sweep_require_relative() {
  [[ -n "${rs_sweep_remote}" ]] || return 0
  local tag="$1" flag="$2" path="$3"
  if [[ "${path}" == /* || "/${path}/" == */../* ]]; then
    rs_usage_die "${tag}" "${flag} '${path}': with --remote every path must be relative to the repository root, without '..'"
  fi
}

# rs_sweep_require <tag> <file or folder>...: each must exist (the inputs of the sweep), else
# exit 2 naming it. Call it before anything is written. With --list nothing is checked (the job
# list may name a cluster's paths).
rs_sweep_require() {
  local tag="$1" p
  shift
  ((rs_sweep_list_only)) && return 0
  ((rs_sweep_scores_only)) && set -- "$@" "${rs_sweep_bin}/evaluate"
  for p in "$@"; do
    [[ -e "${p}" ]] || rs_bad_input_die "${tag}" "${p}: missing (run scripts/reproduce.sh, or pass --data/--models/--bin)"
  done
}

# rs_sweep_inputs <path>...: the inputs every job reads (executables, the reference dataset, the
# model and tuning files, and the files the tools read by default), relative to the repository
# root. Remote mode copies them to every host once, before its first job (parallel --basefile).
rs_sweep_inputs() {
  rs_sweep_input_files+=("$@")
  ((!rs_sweep_scores_only)) || rs_sweep_input_files+=("${rs_sweep_bin}/evaluate")
}

# rs_sweep_print_job <folder> <job>: prints the job line that writes <folder> (ekf-run's --out, or
# one estimator folder of it). With --scores-only the line also removes the folder's old score
# files first (the job makes them again), and after the job, if the folder exists, scores it
# (evaluate score --remove-estimates: the score files are written, synced and renamed before the
# estimates are deleted); the line's exit status stays the job's (a failed scoring fails it too).
# A job that made no folder is not scored, so its log's last line still says why.
rs_sweep_print_job() {
  local folder="$1" job="$2"
  if ((!rs_sweep_scores_only)); then
    printf '%s\n' "${job}"
    return
  fi
  local q
  q="$(printf '%q' "${folder}")"
  # shellcheck disable=SC2016  # $? and $s belong to the job's shell
  printf 'rm -f -- %s/scores.tsv %s/*/scores.tsv && %s; s=$?; if [[ -d %s ]]; then %q score %s --reference %q --remove-estimates --jobs 1 || exit; fi; exit "$s"\n' \
    "${q}" "${q}" "${job}" "${q}" "${rs_sweep_bin}/evaluate" "${q}" "${rs_sweep_data}"
}

# rs_sweep_files [--transfer <path>]... [--return <path>]...: the files of the job that the job
# generator prints next: those it alone reads (copied to its host before it runs: parallel
# --transferfile) and those it writes (copied back after it ran: parallel --return), relative to
# the repository root. A returned folder comes back whole, so two jobs must not return the same
# folder (the noise sweep returns <out>/<estimator>). Call it once before each job line; every job
# of a sweep names as many of each.
rs_sweep_files() {
  local transfers=() returns=()
  while (($# > 0)); do
    case "$1" in
      --transfer) transfers+=("$2") ;;
      --return) returns+=("$2") ;;
      *) rs_die rs_sweep_files "unknown argument '$1' (a bug of the sweep script)" ;;
    esac
    shift 2
  done
  if ((${#rs_sweep_job_files[@]} == 0)); then
    rs_sweep_n_transfer=${#transfers[@]}
    rs_sweep_n_return=${#returns[@]}
  elif ((${#transfers[@]} != rs_sweep_n_transfer || ${#returns[@]} != rs_sweep_n_return)); then
    rs_die rs_sweep_files "job $((${#rs_sweep_job_files[@]} + 1)) names ${#transfers[@]} transfers and ${#returns[@]} returns, job 1 ${rs_sweep_n_transfer} and ${rs_sweep_n_return} (a bug of the sweep script)"
  fi
  local joined=""
  ((${#transfers[@]} + ${#returns[@]} == 0)) \
    || joined="$(printf '\t%s' "${transfers[@]+"${transfers[@]}"}" "${returns[@]+"${returns[@]}"}")"
  rs_sweep_job_files+=("${joined}")
}

# rs_sweep_write_jobs <name> <function>: writes what <function> prints, one job a line, to the job
# list <results>/sweeps/<name>/jobs.txt (through a .tmp and a rename) and sets rs_sweep_jobs_file.
# The files the jobs named with rs_sweep_files go with them into remote.tsv beside it (the job,
# its transfers, its returns; tab-separated). With --list it then prints the list and exits 0.
rs_sweep_write_jobs() {
  local name="$1" generate="$2"
  rs_sweep_jobs_file="${rs_sweep_results}/sweeps/${name}/jobs.txt"
  local remote_tsv="${rs_sweep_results}/sweeps/${name}/remote.tsv"
  mkdir -p "$(dirname "${rs_sweep_jobs_file}")"
  rs_sweep_job_files=()
  "${generate}" > "${rs_sweep_jobs_file}.tmp"
  local n
  n="$(wc -l < "${rs_sweep_jobs_file}.tmp")"
  ((${#rs_sweep_job_files[@]} == n)) \
    || rs_die rs_sweep_write_jobs "${name}: ${n} jobs but ${#rs_sweep_job_files[@]} rs_sweep_files calls (a bug of the sweep script)"
  local i=0 line
  while IFS= read -r line; do
    printf '%s%s\n' "${line}" "${rs_sweep_job_files[i]}"
    i=$((i + 1))
  done < "${rs_sweep_jobs_file}.tmp" > "${remote_tsv}.tmp"
  mv -f "${remote_tsv}.tmp" "${remote_tsv}"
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
  local status=0
  if [[ -n "${rs_sweep_remote}" ]]; then
    rs_log "${tag}" "${total} jobs (${done_before} already finished) on the hosts of ${rs_sweep_remote}; joblog ${joblog}"
    rs_sweep_run_remote "${tag}" "${name}" "${joblog}" "${resume[@]}" || status=$?
  else
    rs_log "${tag}" "${total} jobs (${done_before} already finished), ${rs_sweep_jobs} at once; joblog ${joblog}"
    parallel --jobs "${rs_sweep_jobs}" --joblog "${joblog}" "${resume[@]}" \
      "bash -c {} > ${dir}/logs/{#}.log 2>&1" :::: "${jobs_file}" || status=$?
  fi
  local failed
  failed="$(rs_sweep_failed "${joblog}")"
  if [[ -n "${failed}" ]]; then
    rs_log "${tag}" "failed jobs (number, exit status, command; logs in ${dir}/logs/<number>.log):"
    printf '%s\n' "${failed}" >&2
    rs_log "${tag}" "the other jobs finished; rerun with --retry-failed after fixing the cause"
    return 1
  fi
  if ((rs_sweep_returns_missing)); then
    rs_log "${tag}" "the results of some jobs did not come back (above); run the same command again"
    return 1
  fi
  ((status == 0)) || { rs_log "${tag}" "GNU parallel exited with ${status}"; return 1; }
  rs_log "${tag}" "all ${total} jobs finished"
  return 0
}

# rs_sweep_run_remote <tag> <name> <joblog> <resume option>: remote mode of rs_sweep_run. Runs
# <results>/sweeps/<name>/remote.tsv with GNU parallel on the hosts of --remote, in one work
# folder per host (see rs_sweep_remote_workdir_of):
#   --basefile     each rs_sweep_inputs path, copied once to every host before its first job
#   --transferfile each job's own inputs (the columns after the job), before it runs
#   --return       each job's results (the columns after those) and its log, after it ran
# with rsync -rLDzR (-L: a symlinked input arrives as the file or folder it points to). The job
# runs as in local mode, `bash -c <job> > logs/<n>.log 2>&1`, in the work folder. The joblog and
# --resume are local, as in local mode; a job the joblog calls finished whose results did not
# come back is dropped from the joblog (so a rerun runs it again) and rs_sweep_returns_missing is
# set. At the end (unless interrupted) the work folders are removed from every host. Nothing is
# copied if no job is left to run. Returns parallel's status (0 if nothing ran).
rs_sweep_run_remote() {
  local tag="$1" name="$2" joblog="$3" resume_option="$4"
  local dir="${rs_sweep_results}/sweeps/${name}"
  local remote_tsv="${dir}/remote.tsv" logs="${dir}/logs"
  local workdir
  workdir="$(rs_sweep_remote_workdir_of "${name}")"
  local common=(--sshloginfile "${rs_sweep_remote}")
  [[ -z "${rs_sweep_ssh}" ]] || common+=(--ssh "${rs_sweep_ssh}")
  local args=("${common[@]}" --joblog "${joblog}" "${resume_option}" --workdir "${workdir}" --rsync-opts -rLDzR --colsep '\t')
  if ((rs_sweep_jobs_given)); then args+=(--jobs "${rs_sweep_jobs}"); else args+=(--jobs 100%); fi
  local f k column=2
  for f in "${rs_sweep_input_files[@]}"; do args+=(--basefile "${f}"); done
  for ((k = 0; k < rs_sweep_n_transfer; ++k)); do args+=(--transferfile "{$((column++))}"); done
  for ((k = 0; k < rs_sweep_n_return; ++k)); do args+=(--return "{$((column++))}"); done
  args+=(--return "${logs}/{#}.log")
  # Nothing to run (every job in the joblog; with --retry-failed, every one finished): no copying,
  # only the removal of a work folder an interrupted run left.
  local total skipped
  total="$(grep -c . "${remote_tsv}")"
  if [[ "${resume_option}" == --resume-failed ]]; then
    skipped="$(rs_sweep_finished "${joblog}")"
  else
    skipped="$(rs_sweep_logged "${joblog}")"
  fi
  local q_logs status=0
  q_logs="$(printf '%q' "${logs}")"
  if ((skipped < total)); then
    rs_log "${tag}" "work folder ${workdir} on each host; inputs copied there once: ${rs_sweep_input_files[*]}"
    parallel "${args[@]}" "mkdir -p ${q_logs} && bash -c {1} > ${q_logs}/{#}.log 2>&1" :::: "${remote_tsv}" || status=$?
    rs_sweep_check_returns "${tag}" "${joblog}" "${remote_tsv}" || rs_sweep_returns_missing=1
  fi
  # The work folders: removed on every host (a host that cannot be reached keeps its folder).
  local q_workdir
  q_workdir="$(printf '%q' "${workdir}")"
  parallel "${common[@]}" --nonall "rm -rf -- ${q_workdir}; rmdir ridesense-sweeps 2>/dev/null; true" \
    || rs_log "${tag}" "could not remove the work folder ${workdir} on every host"
  return "${status}"
}

# rs_sweep_remote_workdir_of <name>: the work folder of the sweep on each host,
# <--remote-workdir or ridesense-sweeps>/<name>-<12 hex digits of sha256(this host's name and the
# absolute results folder)>: the same for a rerun of the same sweep (a resume reuses what is
# there), another for another results folder or another submitting machine.
rs_sweep_remote_workdir_of() {
  local key
  key="$(printf '%s:%s' "$(uname -n)" "$(readlink -m "${rs_sweep_results}")" | sha256sum | cut -c1-12)"
  printf '%s/%s-%s\n' "${rs_sweep_remote_workdir:-ridesense-sweeps}" "$1" "${key}"
}

# rs_sweep_check_returns <tag> <joblog> <remote.tsv>: every file to return of each job the joblog
# records as finished must exist here. A job whose results are missing is dropped from the joblog
# (its lines removed, through a .tmp and a rename), so that a rerun runs it again; each is named.
# Returns 1 if any was missing.
rs_sweep_check_returns() {
  local tag="$1" joblog="$2" remote_tsv="$3"
  [[ -f "${joblog}" ]] || return 0
  local seq missing=() fields f
  while IFS= read -r seq; do
    IFS=$'\t' read -r -a fields < <(sed -n "${seq}p" "${remote_tsv}")
    for f in "${fields[@]:$((1 + rs_sweep_n_transfer))}"; do
      if [[ ! -e "${f}" ]]; then
        rs_log "${tag}" "job ${seq} finished but its result ${f} did not come back; it will run again"
        missing+=("${seq}")
        break
      fi
    done
  done < <(awk -F'\t' 'NR > 1 { last[$1] = $7; sig[$1] = $8 } END { for (s in last) if (last[s] == 0 && sig[s] == 0) print s }' "${joblog}" | sort -n)
  ((${#missing[@]} == 0)) && return 0
  awk -F'\t' -v drop="${missing[*]}" 'BEGIN { n = split(drop, d, " "); for (i = 1; i <= n; ++i) gone[d[i]] = 1 }
                                       NR == 1 || !($1 in gone)' "${joblog}" > "${joblog}.tmp"
  mv -f "${joblog}.tmp" "${joblog}"
  return 1
}

# rs_sweep_finished <joblog>: number of jobs whose last joblog entry has exit status 0.
rs_sweep_finished() {
  [[ -f "$1" ]] || { echo 0; return; }
  awk -F'\t' 'NR > 1 { last[$1] = $7 } END { n = 0; for (s in last) if (last[s] == 0) ++n; print n }' "$1"
}

# rs_sweep_logged <joblog>: number of jobs the joblog has an entry for (what --resume skips).
rs_sweep_logged() {
  [[ -f "$1" ]] || { echo 0; return; }
  awk -F'\t' 'NR > 1 && !($1 in seen) { seen[$1] = 1; ++n } END { print n + 0 }' "$1"
}

# rs_sweep_failed <joblog>: "<seq> <exit> <command>" for each job whose last entry failed.
rs_sweep_failed() {
  [[ -f "$1" ]] || return 0
  awk -F'\t' 'NR > 1 { last[$1] = $7; sig[$1] = $8; cmd[$1] = $9 }
              END { for (s in last) if (last[s] != 0 || sig[s] != 0) printf "  %s exit %s signal %s: %s\n", s, last[s], sig[s], cmd[s] }' "$1" | sort -n
}
