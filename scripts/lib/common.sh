# shellcheck shell=bash
# Shared helpers for the ridesense shell drivers. Source it, do not run it:
#   source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"
# Every helper is prefixed rs_ so that it cannot clash with a caller's names.

# The repository root: two levels up from this file (scripts/lib/common.sh).
rs_repo_root() {
  local here
  here="$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")"
  (cd "${here}/../.." && pwd -P)
}

# rs_log <tag> <message...>: one line on stderr, prefixed with the tool name.
rs_log() {
  local tag="$1"
  shift
  printf '%s: %s\n' "${tag}" "$*" >&2
}

# rs_die <tag> <message...>: one line on stderr, then exit 1 (a failed run or write).
rs_die() {
  rs_log "$@"
  exit 1
}

# rs_bad_input_die <tag> <message...>: one line on stderr, then exit 2 (an input file or folder
# that is missing or cannot be used).
rs_bad_input_die() {
  rs_log "$@"
  exit 2
}

# rs_usage_die <tag> <message...>: "<tag>: <message> (see --help)" on stderr, then exit 2 (a bad
# or missing argument; the message names the flag and the value).
rs_usage_die() {
  local tag="$1"
  shift
  rs_bad_input_die "${tag}" "$* (see --help)"
}

# rs_need_value <tag> <flag> <number of arguments left, the flag included>: a usage error unless
# the flag has a value after it.
rs_need_value() {
  (($3 >= 2)) || rs_usage_die "$1" "$2 needs a value"
}

# rs_require_positive_int <tag> <flag> <value>: a usage error unless value is an integer >= 1.
rs_require_positive_int() {
  rs_is_positive_int "$3" || rs_usage_die "$1" "$2 expects a positive integer, got '$3'"
}

# rs_now_us: wall-clock time in microseconds (integer). EPOCHREALTIME uses the
# locale's decimal separator, so strip either '.' or ','.
rs_now_us() {
  local t="${EPOCHREALTIME}"
  t="${t//[.,]/}"
  printf '%s\n' "$((10#${t}))"
}

# rs_format_us <microseconds>: "12.345 s" (for printing stage times).
rs_format_us() {
  local us="$1"
  printf '%d.%03d s' "$((us / 1000000))" "$(((us % 1000000) / 1000))"
}

# rs_is_positive_int <value>: true if value is a decimal integer >= 1.
rs_is_positive_int() {
  [[ "$1" =~ ^[1-9][0-9]*$ ]]
}

# rs_nproc: number of usable processors (1 if it cannot be told).
rs_nproc() {
  nproc 2>/dev/null || getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1
}
