#!/usr/bin/env bash
# Install missing dependencies, configure, build and run the test suite.
#
#   scripts/test.sh [--sanitize | --sanitize-subset] [--jobs N] [--dry-run] [--] [ctest args...]
#
# Release build in build/, or with --sanitize an ASan+UBSan RelWithDebInfo build in
# build-sanitize/ (with --sanitize-subset only the targets of the tests labelled `sanitize`, which
# CI runs). Exits with ctest's status (or the first failing stage's). Works from any cwd.
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"

readonly TAG=test.sh

usage() {
  cat <<'EOF'
usage: scripts/test.sh [--sanitize | --sanitize-subset] [--jobs N] [--dry-run] [--] [ctest args...]

Runs scripts/install_deps.sh, configures with CMake, builds, then runs
  ctest --output-on-failure --no-tests=error -j N [ctest args...]
and exits with ctest's status. Prints the wall time of each stage at the end.

  --sanitize   build in build-sanitize/ with -DRIDESENSE_SANITIZE=ON and
               CMAKE_BUILD_TYPE=RelWithDebInfo, but -O1 -g1 (default: build/,
               Release), and run the whole suite there
  --sanitize-subset
               the same build folder and flags, but build only the target
               ridesense_sanitize_subset and run only  ctest -L sanitize : the
               io tests, the estimation kernels (math, reduced, estimation) and
               a replay of the fuzz corpora under ASan + UBSan, what .ci/run
               runs (docs/testing.md, "Sanitizers")
  --jobs N     parallel build jobs and parallel tests (default: nproc)
  --dry-run    print the commands, run nothing
  --           pass everything after it to ctest unchanged
  -h, --help   show this help

Any other argument goes to ctest, e.g.  scripts/test.sh -R random  or  scripts/test.sh -L fast
EOF
}

sanitize=0
subset=0
dry_run=0
jobs="$(rs_nproc)"
ctest_args=()
while (($# > 0)); do
  case "$1" in
    --sanitize) sanitize=1 ;;
    --sanitize-subset)
      sanitize=1
      subset=1
      ;;
    --dry-run) dry_run=1 ;;
    --jobs)
      rs_need_value "${TAG}" "$1" $#
      jobs="$2"
      shift
      ;;
    --jobs=*) jobs="${1#--jobs=}" ;;
    -h | --help)
      usage
      exit 0
      ;;
    --)
      shift
      ctest_args+=("$@")
      break
      ;;
    *) ctest_args+=("$1") ;;
  esac
  shift
done
rs_require_positive_int "${TAG}" --jobs "${jobs}"

repo_root="$(rs_repo_root)"
cd "${repo_root}"

if ((sanitize)); then
  build_dir=build-sanitize
  # -O1 -g1 (line tables: stacks keep file:line): the level ASan recommends, and much faster to
  # compile than RelWithDebInfo's -O2 -g on the Eigen-heavy files (ekf_test.cpp: 74 s against
  # 500 s on the shared 2-core machine), which is what lets CI afford the subset.
  cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DRIDESENSE_SANITIZE=ON
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG")
  # -fsanitize=undefined only reports and carries on by default: make UB fail the test.
  # gtest_discover_tests runs the test binaries during the build, so export before building.
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
else
  build_dir=build
  cmake_args=(-DCMAKE_BUILD_TYPE=Release -DRIDESENSE_SANITIZE=OFF)
fi
build_args=()
if ((subset)); then
  # The subset's tests and fuzz replays, and only the libraries they link (not pipeline, apps).
  build_args=(--target ridesense_sanitize_subset)
  ctest_args=(-L sanitize "${ctest_args[@]}")
fi

# Stage timing: names and durations, printed at exit whatever the outcome.
stage_names=()
stage_us=()
stage_rc=()
total_start_us="$(rs_now_us)"

# shellcheck disable=SC2317  # invoked through the EXIT trap
print_times() {
  local rc=$? i
  ((${#stage_names[@]} > 0)) || return "${rc}"
  echo
  echo "${TAG}: stage wall times (${build_dir}$( ((subset)) && echo ", sanitized subset"), ${jobs} jobs):"
  for i in "${!stage_names[@]}"; do
    printf '  %-10s %12s  %s\n' "${stage_names[i]}" "$(rs_format_us "${stage_us[i]}")" \
      "$( ((stage_rc[i] == 0)) && echo ok || echo "FAILED (exit ${stage_rc[i]})")"
  done
  printf '  %-10s %12s\n' total "$(rs_format_us "$(($(rs_now_us) - total_start_us))")"
  return "${rc}"
}
trap print_times EXIT

# stage <name> <command...>: run (or with --dry-run print) one stage and record its time.
# Returns the command's status so the caller decides whether to go on.
stage() {
  local name="$1" start rc=0
  shift
  echo "${TAG}: [${name}] $(printf '%q ' "$@")"
  ((dry_run)) && return 0
  start="$(rs_now_us)"
  "$@" || rc=$?
  stage_names+=("${name}")
  stage_us+=("$(($(rs_now_us) - start))")
  stage_rc+=("${rc}")
  return "${rc}"
}

stage deps ./scripts/install_deps.sh || exit
stage configure cmake -S . -B "${build_dir}" "${cmake_args[@]}" || exit
stage build cmake --build "${build_dir}" --parallel "${jobs}" "${build_args[@]}" || exit
status=0
stage test ctest --test-dir "${build_dir}" --output-on-failure --no-tests=error -j "${jobs}" \
  "${ctest_args[@]}" || status=$?
exit "${status}"
