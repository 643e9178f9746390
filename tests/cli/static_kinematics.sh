#!/usr/bin/env bash
# cli_static_kinematics: `mbsim static` prints the static equilibrium; `mbsim kinematics` writes
# a CSV sweep of one corner; a bad corner name is bad input (exit 2, one line).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

VEH=$ROOT/configs/vehicle.yaml

run_capture "$TMP/static" "$MBSIM" static --vehicle "$VEH"
expect_rc 0 "$RC" "mbsim static" "$TMP/static"
static_out=$(cat "$TMP/static/stdout")
expect_contains "$static_out" "front axle load share" "mbsim static"
expect_contains "$static_out" "converged" "mbsim static"
share=$(sed -n -E 's/.*front axle load share *([0-9.]+) *%.*/\1/p' <<<"$static_out")
[[ -n $share ]] || fail "mbsim static: no number after 'front axle load share' in:"$'\n'"$static_out"
awk -v s="$share" 'BEGIN { exit !(s > 40 && s < 60) }' ||
  fail "mbsim static: front axle load share $share %: expected a plausible 40-60 % for the paper vehicle"
# Strut length of RL at static equilibrium, for the cross-check with the sweep below.
dl_static=$(awk '$1 == "RL" { print $3 }' <<<"$static_out")

CSV=$TMP/k.csv
run_capture "$TMP/kin" "$MBSIM" kinematics --vehicle "$VEH" --corner RL --points 5 -o "$CSV"
expect_rc 0 "$RC" "mbsim kinematics --corner RL --points 5 -o $CSV" "$TMP/kin"
[[ -s $CSV ]] || fail "mbsim kinematics -o $CSV: expected a non-empty CSV file, got none"
[[ ! -e $CSV.tmp ]] || fail "mbsim kinematics -o $CSV: left $CSV.tmp behind"
rows=$(awk 'END { print NR }' "$CSV")
[[ $rows == 6 ]] || fail "$CSV: expected a header and 5 data rows (6 lines), got $rows:"$'\n'"$(cat "$CSV")"
header=$(head -n1 "$CSV")
[[ $header =~ ^[A-Za-z_] ]] || fail "$CSV: expected a header line of column names, got: $header"
expect_contains "$header" "strut_length" "$CSV header"
expect_contains "$header" "motion_ratio" "$CSV header"
# Every data row: as many fields as the header, all numbers.
awk -F, 'NR == 1 { n = NF; next }
  NF != n { printf "row %d has %d fields, the header %d\n", NR, NF, n; bad = 1 }
  { for (i = 1; i <= NF; ++i) if ($i !~ /^[-+]?[0-9.]+([eE][-+]?[0-9]+)?$/) {
      printf "row %d field %d is not a number: %s\n", NR, i, $i; bad = 1 } }
  END { exit bad }' "$CSV" >"$TMP/csv_check" || fail "$CSV: $(cat "$TMP/csv_check")"
# The middle row of a -0.08..0.08 sweep is the static position: its strut length is the static one.
if [[ -n $dl_static ]]; then
  col=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i ~ /^strut_length/) print i }' "$CSV")
  dl_mid=$(awk -F, -v c="$col" 'NR == 4 { print $c }' "$CSV")
  awk -v a="$dl_mid" -v b="$dl_static" 'BEGIN { d = a - b; exit !(d < 1e-5 && d > -1e-5) }' ||
    fail "kinematics RL at zero travel: strut length $dl_mid m, expected the static $dl_static m"
fi

# Standard output when no -o is given.
run_capture "$TMP/kin_stdout" "$MBSIM" kinematics --vehicle "$VEH" --corner FR --points 3
expect_rc 0 "$RC" "mbsim kinematics --corner FR --points 3" "$TMP/kin_stdout"
rows=$(awk 'END { print NR }' "$TMP/kin_stdout/stdout")
[[ $rows == 4 ]] || fail "mbsim kinematics --points 3 (stdout): expected 4 lines, got $rows"

run_capture "$TMP/kin_bad" "$MBSIM" kinematics --vehicle "$VEH" --corner XX -o "$TMP/bad.csv"
expect_rc 2 "$RC" "mbsim kinematics --corner XX" "$TMP/kin_bad"
lines=$(awk 'END { print NR }' "$TMP/kin_bad/stderr")
[[ $lines == 1 ]] || fail "mbsim kinematics --corner XX: expected one line on stderr, got $lines:"$'\n'"$(cat "$TMP/kin_bad/stderr")"
msg=$(cat "$TMP/kin_bad/stderr")
[[ $msg == "mbsim: "* ]] || fail "mbsim kinematics --corner XX: expected 'mbsim: ...', got: $msg"
expect_contains "$msg" "--corner" "mbsim kinematics --corner XX"
expect_contains "$msg" "XX" "mbsim kinematics --corner XX"
[[ ! -e $TMP/bad.csv ]] || fail "mbsim kinematics --corner XX: wrote $TMP/bad.csv anyway"

echo "cli_static_kinematics: ok (front axle load share $share %)"
