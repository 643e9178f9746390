# Shared helpers of the command-line tests (tests/cli/*.sh). Sourced, never run by ctest itself.
#
#   source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
#
# Arguments of every test script: <path to mbsim> <repository root>.
# Sets MBSIM, ROOT, TMP (a private mktemp -d folder, removed on exit unless KEEP_TMP=1) and PY
# (Debian's /usr/bin/python3, the one with h5py; the python3 on PATH may lack it; override with
# RIDESENSE_PYTHON=/path/to/python3, e.g. to try the skip paths).
# A failed assertion prints "FAIL: <test>: <what was expected and what happened>" to stderr and
# exits 1. SKIP_CODE (77) is what a test exits with when a dependency is missing; CMake maps it
# to "skipped" through the SKIP_RETURN_CODE property.

if (($# < 2)); then
  echo "usage: $0 <path to mbsim> <repository root>" >&2
  exit 2
fi
MBSIM=$(readlink -f "$1")
ROOT=$(readlink -f "$2")
TEST_NAME=$(basename "$0" .sh)
PY=${RIDESENSE_PYTHON:-/usr/bin/python3}
# shellcheck disable=SC2034  # used by the scripts that source this file
readonly SKIP_CODE=77
[[ -x $MBSIM ]] || { echo "FAIL: $TEST_NAME: mbsim binary '$1' is not executable" >&2; exit 1; }
[[ -f $ROOT/configs/vehicle.yaml ]] || { echo "FAIL: $TEST_NAME: '$2' is not the repository root" >&2; exit 1; }

TMP=$(mktemp -d "${TMPDIR:-/tmp}/ridesense-${TEST_NAME}.XXXXXX")
cleanup() {
  local rc=$?
  if [[ ${KEEP_TMP:-0} == 1 ]]; then
    echo "note: KEEP_TMP=1, kept $TMP" >&2
  else
    rm -rf "$TMP"
  fi
  return $rc
}
trap cleanup EXIT

fail() {
  echo "FAIL: $TEST_NAME: $*" >&2
  exit 1
}

note() { echo "-- $*"; }

# A check that found a genuine defect of mbsim (not of the test): printed, not failed, unless
# RIDESENSE_CLI_STRICT=1. Every use says what was expected and what mbsim did.
known_bug() {
  if [[ ${RIDESENSE_CLI_STRICT:-0} == 1 ]]; then
    fail "KNOWN MBSIM BUG: $*"
  fi
  echo "KNOWN MBSIM BUG (reported, not failed; RIDESENSE_CLI_STRICT=1 makes it fail): $*"
}

# run_capture <dir> <cmd...>: runs the command with stdout in <dir>/stdout, stderr in <dir>/stderr
# and sets RC to its exit status (never trips set -e).
run_capture() {
  local dir=$1
  shift
  mkdir -p "$dir"
  # shellcheck disable=SC2034  # RC is read by the caller
  RC=0
  # shellcheck disable=SC2034  # RC is read by the caller
  "$@" >"$dir/stdout" 2>"$dir/stderr" || RC=$?
}

# expect_rc <expected> <actual> <what> [<dir with stdout/stderr to show>]
expect_rc() {
  if [[ $2 != "$1" ]]; then
    local extra=""
    if [[ -n ${4:-} ]]; then
      extra=$'\n'"--- stdout:"$'\n'"$(head -c 2000 "$4/stdout")"$'\n'"--- stderr:"$'\n'"$(head -c 2000 "$4/stderr")"
    fi
    fail "$3: expected exit status $1, got $2$extra"
  fi
}

# expect_contains <text> <needle> <what>: fixed-string search.
expect_contains() {
  if [[ $1 != *"$2"* ]]; then
    fail "$3: expected the text to contain '$2'; got:"$'\n'"$1"
  fi
}

expect_not_contains() {
  if [[ $1 == *"$2"* ]]; then
    fail "$3: expected the text NOT to contain '$2'; got:"$'\n'"$1"
  fi
}

# count_files <dir> <glob>: number of files in <dir> matching <glob> (0 if <dir> is missing).
count_files() {
  local n=0 f
  [[ -d $1 ]] || { echo 0; return; }
  for f in "$1"/$2; do
    [[ -e $f ]] && n=$((n + 1))
  done
  echo "$n"
}

# have_python_modules <module...>: true if /usr/bin/python3 imports all of them.
have_python_modules() {
  [[ -x $PY ]] || return 1
  local m
  for m in "$@"; do
    "$PY" -c "import $m" >/dev/null 2>&1 || return 1
  done
}

# check_h5_status_complete <dir> <label>: with h5py, every <dir>/*.h5 has the root attribute
# status = "complete" and, if it has /truth/z, 7 columns there; fails naming each bad file.
# Without h5py prints a NOTE and returns 0 (the callers also check with mbsim summary).
check_h5_status_complete() {
  local dir="$1" label="$2"
  if ! have_python_modules h5py; then
    echo "NOTE: $PY with h5py not available: $label: status attributes checked by mbsim summary only"
    return 0
  fi
  "$PY" - "$dir" "$label" <<'PYEOF' || exit 1
import sys
from pathlib import Path

import h5py

bad = []
for p in sorted(Path(sys.argv[1]).glob("*.h5")):
    with h5py.File(p, "r") as f:
        s = f.attrs.get("status")
        s = s.decode() if isinstance(s, bytes) else s
        if s != "complete":
            bad.append(f"{p.name}: status {s!r}, expected 'complete'")
        if "truth/z" in f and f["truth/z"].shape[1] != 7:
            bad.append(f"{p.name}: /truth/z shape {f['truth/z'].shape}, expected [N, 7]")
for b in bad:
    print(f"FAIL: {sys.argv[2]}: " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
PYEOF
}
