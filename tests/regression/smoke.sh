#!/usr/bin/env bash
# regression_smoke: the stored-answer regression. Runs mbsim generate on scenarios/smoke.yaml,
# fitmodel fit and openloop, tuneq and ekf-run with both estimators (tests/regression/answers.sh)
# and compares the named summaries with tests/regression/smoke_answers.txt under the weighted
# tolerance stated there. A change of physics moves them and fails this test; if the change is
# meant, refresh the answers knowingly: scripts/refresh_regression.sh (docs/testing.md).
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=../cli/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh" "$@"   # MBSIM, ROOT, TMP, fail
# shellcheck source-path=SCRIPTDIR source=answers.sh
source "$(dirname "${BASH_SOURCE[0]}")/answers.sh"
BIN=$(dirname "$MBSIM")
ANSWERS=$ROOT/tests/regression/smoke_answers.txt
[[ -f $ANSWERS ]] || fail "no stored answers at $ANSWERS (write them with scripts/refresh_regression.sh)"

regression_values "$BIN" "$ROOT" "$TMP/work" >"$TMP/fresh.txt" || fail "the chain did not run (above)"
count=$(grep -c . "$TMP/fresh.txt")
((count >= 50)) || fail "expected at least 50 answers, computed $count:"$'\n'"$(cat "$TMP/fresh.txt")"
if ! report=$(regression_compare "$ANSWERS" "$TMP/fresh.txt"); then
  fail "answers outside |fresh - stored| <= $RIDESENSE_RTOL |stored| + $RIDESENSE_ATOL (a change of physics?" \
    "if it is meant: scripts/refresh_regression.sh):"$'\n'"$report"
fi
echo "regression_smoke: ok ($count answers within $RIDESENSE_RTOL relative + $RIDESENSE_ATOL absolute)"
