#!/usr/bin/env bash
# cli_help: `mbsim --help` and `mbsim <subcommand> --help` exit 0 and name the key options.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

# check_help <expected words...> -- <mbsim args...>
check_help() {
  local words=()
  while [[ $1 != -- ]]; do words+=("$1"); shift; done
  shift
  local label="mbsim $*"
  run_capture "$TMP/help" "$MBSIM" "$@"
  expect_rc 0 "$RC" "$label" "$TMP/help"
  local out
  out=$(cat "$TMP/help/stdout")
  [[ -n $out ]] || fail "$label: expected help text on stdout, got nothing"
  local w
  for w in "${words[@]}"; do
    expect_contains "$out" "$w" "$label"
  done
}

check_help Usage generate static kinematics summary -- --help
check_help Usage --vehicle --sensors --scenarios --out --jobs --force --only --quiet \
  --accelerometer-noise-scale --gyroscope-noise-scale --deflection-noise-scale -- generate --help
check_help Usage --vehicle --speed -- static --help
check_help Usage --vehicle --corner --min --max --points --output FL RR -- kinematics --help
check_help Usage folder -- summary --help

# No subcommand is a usage error: non-zero, and the reason is said.
run_capture "$TMP/nosub" "$MBSIM"
[[ $RC != 0 ]] || fail "mbsim without a subcommand: expected a non-zero exit status, got 0"
expect_contains "$(cat "$TMP/nosub/stderr")" "subcommand" "mbsim without a subcommand (stderr)"

echo "cli_help: ok"
