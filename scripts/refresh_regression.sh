#!/usr/bin/env bash
# Rewrites the stored answers of the smoke regression knowingly. What it does and its options:
# usage() below (scripts/refresh_regression.sh --help prints it).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
# shellcheck source-path=SCRIPTDIR source=../tests/regression/answers.sh
source "$(rs_repo_root)/tests/regression/answers.sh"
readonly TAG=refresh_regression.sh

usage() {
  cat <<'EOF'
Rewrites tests/regression/smoke_answers.txt, the stored answers of the ctest regression_smoke,
from a fresh run of the chain on scenarios/smoke.yaml (mbsim generate, fitmodel fit and
openloop, tuneq, ekf-run with both estimators; tests/regression/answers.sh). First it prints
every answer that differs from the stored one, old and new value, marked OUTSIDE where the
difference is beyond the test's tolerance: read them, and refresh only for a change of results
that is meant (a physics or model change), saying so in the commit message.

  scripts/refresh_regression.sh [--bin DIR] [--check]

  --bin DIR   folder of the ridesense executables (default: build/apps)
  --check     print the differences only; write nothing (exit 1 if any is outside the tolerance)
  -h, --help  this help
EOF
}

bin=build/apps
check_only=0
while (($# > 0)); do
  case "$1" in
    --bin) rs_need_value "${TAG}" "$1" $#; bin="$2"; shift ;;
    --check) check_only=1 ;;
    -h | --help) usage; exit 0 ;;
    *) rs_usage_die "${TAG}" "unknown argument '$1'" ;;
  esac
  shift
done
root="$(rs_repo_root)"
[[ "${bin}" = /* ]] || bin="${PWD}/${bin}"
for exe in mbsim fitmodel tuneq ekf-run evaluate; do
  [[ -x "${bin}/${exe}" ]] || rs_bad_input_die "${TAG}" "${bin}/${exe}: not found (build first, or pass --bin)"
done
answers="${root}/tests/regression/smoke_answers.txt"
work="$(mktemp -d "${TMPDIR:-/tmp}/ridesense-refresh.XXXXXX")"
trap 'rm -rf "${work}"' EXIT

regression_values "${bin}" "${root}" "${work}/run" >"${work}/fresh.txt" || rs_die "${TAG}" "the chain did not run (above)"
stored="${answers}"
[[ -f "${stored}" ]] || { stored=/dev/null; echo "(no stored answers yet: every answer is new)"; }
status=0
regression_compare "${stored}" "${work}/fresh.txt" --all || status=$?
if ((check_only)); then
  exit "$((status == 0 ? 0 : 1))"
fi
{
  cat <<EOF
# Stored answers of the ctest regression_smoke (tests/regression/smoke.sh): named scalar
# summaries of mbsim generate, fitmodel fit and openloop, tuneq and ekf-run (both estimators)
# on scenarios/smoke.yaml, computed by tests/regression/answers.sh (which says what each name
# is). Written by scripts/refresh_regression.sh; do not edit by hand.
#
# Tolerance (weighted): a fresh value v passes against the stored s when
#   |v - s| <= ${RIDESENSE_RTOL} |s| + ${RIDESENSE_ATOL}   (the value's SI unit)
# for round-off across compilers, libm versions and machines (CVODE runs at rtol 1e-8), not
# for physics changes, which move these values by far more. Why these numbers:
# tests/regression/answers.sh.
EOF
  cat "${work}/fresh.txt"
} >"${work}/answers.txt"
if [[ -f "${answers}" ]] && cmp -s "${work}/answers.txt" "${answers}"; then
  echo "${TAG}: no answer changed; ${answers} left as it was"
  exit 0
fi
mv "${work}/answers.txt" "${answers}"
echo "${TAG}: wrote $(grep -vc '^#' "${answers}") answers to ${answers}"
