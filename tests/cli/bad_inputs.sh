#!/usr/bin/env bash
# cli_bad_inputs: every kind of bad input to `mbsim generate` exits 2 with exactly one line on
# stderr, "mbsim: <file>:<line>: <key>: <problem> (got <value>; expected <what>)" (docs/configs.md),
# and writes no reference file. Each case breaks a copy of a shipped config with sed.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

CFG=$TMP/cfg
mkdir -p "$CFG"
cp "$ROOT/configs/vehicle.yaml" "$ROOT/configs/sensors.yaml" "$ROOT/scenarios/smoke.yaml" "$CFG/"

# line_of <file> <ERE>: 1-based number of the first line matching, or fail.
line_of() {
  local n
  n=$(grep -n -m1 -E -- "$2" "$1" | cut -d: -f1) || true
  [[ -n $n ]] || fail "test setup: no line matches /$2/ in $1 (did the shipped config change?)"
  echo "$n"
}

# break_copy <case> <vehicle|sensors|smoke> <sed args...>: copies that config to
# $TMP/<case>/<name>.yaml, applies sed, checks that the copy changed; sets BROKEN to its path.
break_copy() {
  local case=$1 kind=$2
  shift 2
  mkdir -p "$TMP/$case"
  BROKEN=$TMP/$case/$kind.yaml
  cp "$CFG/$kind.yaml" "$BROKEN"
  sed -i "$@" "$BROKEN"
  if cmp -s "$CFG/$kind.yaml" "$BROKEN"; then
    fail "test setup ($case): sed $* did not change $kind.yaml (did the shipped config change?)"
  fi
}

# expect_bad <case> <file|-> <line|-> <key|-> <got|-> [-- extra generate args]
# Runs `mbsim generate` with VEH, SEN, SCN (reset to the pristine copies afterwards) and checks:
# exit 2; exactly one line on stderr; it starts with "mbsim: "; it names "<file>:<line>: "
# (or "<file>: " when the line is "-"), "<key>: " and "(got <got>"; no *.h5 in the output folder.
# Leaves the line in MSG for further checks.
VEH=$CFG/vehicle.yaml SEN=$CFG/sensors.yaml SCN=$CFG/smoke.yaml
expect_bad() {
  local case=$1 file=$2 line=$3 key=$4 got=$5
  shift 5
  [[ ${1:-} == -- ]] && shift
  local out=$TMP/$case/out
  mkdir -p "$TMP/$case"
  run_capture "$TMP/$case/run" "$MBSIM" generate --vehicle "$VEH" --sensors "$SEN" \
    --scenarios "$SCN" --out "$out" --quiet "$@"
  local what="$case (mbsim generate ... $*)"
  expect_rc 2 "$RC" "$what" "$TMP/$case/run"
  local lines
  lines=$(awk 'END { print NR }' "$TMP/$case/run/stderr")
  if [[ $lines != 1 ]]; then
    fail "$what: expected exactly one line on stderr, got $lines:"$'\n'"$(cat "$TMP/$case/run/stderr")"
  fi
  MSG=$(head -n1 "$TMP/$case/run/stderr")
  [[ $MSG == "mbsim: "* ]] || fail "$what: expected the line to start with 'mbsim: ', got: $MSG"
  if [[ $file != - ]]; then
    if [[ $line != - ]]; then
      expect_contains "$MSG" "$file:$line: " "$what: file and line"
    else
      expect_contains "$MSG" "$file: " "$what: file"
    fi
  fi
  [[ $key == - ]] || expect_contains "$MSG" "$key: " "$what: key"
  [[ $got == - ]] || expect_contains "$MSG" "(got $got" "$what: value"
  local n
  n=$(count_files "$out" '*.h5')
  [[ $n == 0 ]] || fail "$what: expected no *.h5 in $out, found $n: $(ls "$out")"
  note "$case: $MSG"
  VEH=$CFG/vehicle.yaml SEN=$CFG/sensors.yaml SCN=$CFG/smoke.yaml
}

V0=$CFG/vehicle.yaml

# --- vehicle file -------------------------------------------------------------------------------
# Malformed YAML: a missing comma inside a flow map; yaml-cpp notices it on that line.
n=$(line_of "$V0" '^chassis: \{mass_kg: 1450,')
break_copy malformed_yaml vehicle -e "${n}s/mass_kg: 1450,/mass_kg: 1450/"
VEH=$BROKEN expect_bad malformed_yaml "$BROKEN" "$n" "(document)" -
expect_contains "$MSG" "invalid YAML" "malformed_yaml: problem"

# Unknown key (a typo of gravity_mps2), on the line after gravity_mps2.
n=$(line_of "$V0" '^gravity_mps2:')
break_copy unknown_key vehicle -e "${n}a gravity_mps: 9.81"
VEH=$BROKEN expect_bad unknown_key "$BROKEN" $((n + 1)) gravity_mps gravity_mps
expect_contains "$MSG" "unknown key" "unknown_key: problem"

# Duplicate key: reported at the second occurrence.
n=$(line_of "$V0" '^name:')
break_copy duplicate_key vehicle -e "${n}a name: other_name"
VEH=$BROKEN expect_bad duplicate_key "$BROKEN" $((n + 1)) name -
expect_contains "$MSG" "duplicate key" "duplicate_key: problem"

# Missing key: reported at the line of the map that should hold it (its first key: format).
first=$(line_of "$V0" '^format:')
break_copy missing_key vehicle -e '/^hardpoint_frame:/d'
VEH=$BROKEN expect_bad missing_key "$BROKEN" "$first" hardpoint_frame nothing
expect_contains "$MSG" "missing" "missing_key: problem"

# Wrong type: a word where a number is wanted, and a number where a vector is wanted.
n=$(line_of "$V0" '^chassis: \{mass_kg: 1450,')
break_copy wrong_type_word vehicle -e "${n}s/mass_kg: 1450,/mass_kg: heavy,/"
VEH=$BROKEN expect_bad wrong_type_word "$BROKEN" "$n" chassis.mass_kg heavy
expect_contains "$MSG" "not a number" "wrong_type_word: problem"

break_copy wrong_type_vector vehicle -e "${n}s/inertia_kgm2: \[200, 500, 600\]/inertia_kgm2: 200/"
VEH=$BROKEN expect_bad wrong_type_vector "$BROKEN" "$n" chassis.inertia_kgm2 200

# NaN.
break_copy nan_value vehicle -e "${n}s/mass_kg: 1450,/mass_kg: .nan,/"
VEH=$BROKEN expect_bad nan_value "$BROKEN" "$n" chassis.mass_kg .nan

# Negative mass (front suspension body, the first suspension_body line).
n=$(line_of "$V0" '^  suspension_body: \{mass_kg: 6.5,')
break_copy negative_mass vehicle -e "${n}s/mass_kg: 6.5,/mass_kg: -6.5,/"
VEH=$BROKEN expect_bad negative_mass "$BROKEN" "$n" front.suspension_body.mass_kg -6.5

# Zero spring stiffness (front: the first spring line).
n=$(line_of "$V0" '^  spring: \{stiffness_npm: ')
break_copy zero_stiffness vehicle -e "${n}s/stiffness_npm: [0-9.]*/stiffness_npm: 0/"
VEH=$BROKEN expect_bad zero_stiffness "$BROKEN" "$n" front.spring.stiffness_npm 0
expect_contains "$MSG" "> 0" "zero_stiffness: expectation"

# `yes` where a number is wanted (rear tyre: the last tyre line). YAML 1.1 would read a boolean.
n=$(grep -n -E '^  tyre: \{stiffness_npm: ' "$V0" | tail -n1 | cut -d: -f1)
[[ -n $n ]] || fail "test setup: no rear tyre line in $V0"
break_copy yes_for_number vehicle -e "${n}s/stiffness_npm: [0-9.]*/stiffness_npm: yes/"
VEH=$BROKEN expect_bad yes_for_number "$BROKEN" "$n" rear.tyre.stiffness_npm yes

# Non-axisymmetric wheel (front wheel: Ixx != Izz).
n=$(line_of "$V0" '^  wheel: \{mass_kg: ')
break_copy non_axisymmetric_wheel vehicle -e "${n}s/inertia_kgm2: \[0.800, 1.000, 0.800\]/inertia_kgm2: [0.800, 1.000, 0.900]/"
VEH=$BROKEN expect_bad non_axisymmetric_wheel "$BROKEN" "$n" front.wheel.inertia_kgm2 -
expect_contains "$MSG" "axisymmetric" "non_axisymmetric_wheel: problem"

# Tie-rod inner point on the steering axis (the line through the two ball joints): the upright
# can steer, the corner is no longer a 1-dof mechanism. Found by the multibody model, not by the
# loader, so the message names the file and key but no line.
break_copy tierod_on_steering_axis vehicle \
  -e 's/tierod_inner:      \[-1033, -400, -120\]/tierod_inner:      [-1213, -712.5, -107.5]/'
VEH=$BROKEN expect_bad tierod_on_steering_axis "$BROKEN" - front.hardpoints_mm -
expect_contains "$MSG" "FL" "tierod_on_steering_axis: corner"

# Missing file.
VEH=$TMP/missing_file/no_such_vehicle.yaml \
  expect_bad missing_file "$TMP/missing_file/no_such_vehicle.yaml" - "(document)" -
expect_contains "$MSG" "cannot read" "missing_file: problem"

# --- sensors file -------------------------------------------------------------------------------
n=$(line_of "$CFG/sensors.yaml" '^gyroscope:')
break_copy negative_noise_std sensors -e "${n}s/noise_std_radps: [0-9.]*/noise_std_radps: -0.011/"
SEN=$BROKEN expect_bad negative_noise_std "$BROKEN" "$n" gyroscope.noise_std_radps -0.011

# --- scenario file ------------------------------------------------------------------------------
# Empty run list and no matrix.
n=$(line_of "$CFG/smoke.yaml" '^runs:')
break_copy empty_runs smoke -e '/^  - /d' -e 's/^runs:.*/runs: []/'
grep -q '^matrix:' "$BROKEN" && fail "test setup (empty_runs): smoke.yaml has a matrix"
SCN=$BROKEN expect_bad empty_runs "$BROKEN" "$n" runs -
expect_contains "$MSG" "no runs" "empty_runs: problem"

# --- command line -------------------------------------------------------------------------------
expect_bad jobs_zero - - --jobs 0 -- --jobs 0

expect_bad only_unknown_id - - --only - -- --only no_such_id
expect_contains "$MSG" "no_such_id" "only_unknown_id: value"

expect_bad negative_noise_scale - - --gyroscope-noise-scale - -- --gyroscope-noise-scale -0.5
expect_contains "$MSG" ">= 0" "negative_noise_scale: expectation"
expect_contains "$MSG" "got -0.5" "negative_noise_scale: value"

# A value the option parser (CLI11) cannot convert: also bad input.
run_capture "$TMP/jobs_word" "$MBSIM" generate --vehicle "$VEH" --sensors "$SEN" --scenarios "$SCN" \
  --out "$TMP/jobs_word/out" --quiet --jobs many
[[ $RC != 0 ]] || fail "mbsim generate --jobs many: expected a non-zero exit status, got 0"
[[ $(count_files "$TMP/jobs_word/out" '*.h5') == 0 ]] || fail "mbsim generate --jobs many wrote *.h5"
lines=$(awk 'END { print NR }' "$TMP/jobs_word/stderr")
if [[ $RC != 2 || $lines != 1 || $(head -n1 "$TMP/jobs_word/stderr") != "mbsim: "* ]]; then
  fail "mbsim generate --jobs many: expected exit 2 and one line starting with 'mbsim: '," \
    "got exit $RC and $lines line(s): $(tr '\n' '|' <"$TMP/jobs_word/stderr")"
fi

echo "cli_bad_inputs: ok"
