# shellcheck shell=bash
# The stored-answer regression on scenarios/smoke.yaml: how its answers are computed and
# compared. Sourced by tests/regression/smoke.sh (the ctest) and scripts/refresh_regression.sh
# (which rewrites tests/regression/smoke_answers.txt); never run by itself. docs/testing.md,
# "Test tooling".
#
# An answer is one line "<name> <value>", a named scalar summary of the chain
#   mbsim generate -> fitmodel fit -> fitmodel openloop -> tuneq -> ekf-run (both estimators)
# taken from the tools' own outputs (no Python), values with 17 significant digits:
#   reference.<run>.contact_losses        mbsim summary: tyre contact losses of each run
#   model.z_static.<coordinate>           the fitted model's static state [m, rad]
#   model.<corner>.<coefficient>          its static strut length, lever arms [m] and motion
#                                         ratio polynomial c0, c1, c2 [-, 1/m, 1/m^2]
#   openloop.<run>.<variable>.rmse        fitmodel openloop's runs.csv: RMSE of the reduced
#                                         model run open loop against the reference truth
#   estimate.<estimator>.<shape>.<variable>.rmse   evaluate table --group-by shape (one run per
#                                         shape in smoke.yaml): RMSE of each estimator against
#                                         the truth, per state group [m, rad]
#
# Tolerance, weighted as in the SUNDIALS examples' answer files: a fresh value v passes against
# the stored s when |v - s| <= RIDESENSE_RTOL |s| + RIDESENSE_ATOL. It allows for round-off
# differences between compilers, libm versions and machines, never for a change of physics:
#   RIDESENSE_RTOL = 1e-6: CVODE runs at rtol 1e-8 (vehicle/simulation.h), so a different
#     rounding moves a trajectory, and RMS-type summaries of it, by about 1e-8 relative; 100
#     times that is left as margin. A physics change (a 1 % stiffness change moves these values
#     by 1e-4 to 1e-2 relative) is far outside it.
#   RIDESENSE_ATOL = 1e-10 (in the value's SI unit): values that are round-off themselves (the
#     roll of a symmetric run, ~1e-16; the open-loop errors of the flat run, ~1e-12) are then
#     compared only to 1e-10, far below any physical effect on a ride signal.
readonly RIDESENSE_RTOL=1e-6
readonly RIDESENSE_ATOL=1e-10

# regression_run <work dir> <step> <command...>: runs the command with its output in
# <work dir>/logs/<step>.out; if it fails, says so and shows that output on stderr (status 1).
regression_run() {
  local work=$1 step=$2
  shift 2
  mkdir -p "$work/logs"
  "$@" >"$work/logs/$step.out" 2>&1 || {
    echo "regression: '$step' failed: $*" >&2
    cat "$work/logs/$step.out" >&2
    return 1
  }
}

# regression_values <bin dir> <repository root> <work dir>: runs the chain in <work dir> and
# prints every answer, one "<name> <value>" line, sorted by name. A failing tool prints its
# output to stderr and returns 1.
regression_values() {
  local bin=$1 root=$2 work=$3
  local vehicle=$root/configs/vehicle.yaml sensors=$root/configs/sensors.yaml paper=$root/configs/paper_tables.yaml
  regression_run "$work" generate "$bin/mbsim" generate --vehicle "$vehicle" --sensors "$sensors" \
    --scenarios "$root/scenarios/smoke.yaml" --out "$work/ref" --jobs 2 --quiet || return 1
  regression_run "$work" summary "$bin/mbsim" summary "$work/ref" || return 1
  regression_run "$work" fit "$bin/fitmodel" fit --vehicle "$vehicle" --out "$work/models/reduced.yaml" --samples '' || return 1
  regression_run "$work" openloop "$bin/fitmodel" openloop --model "$work/models/reduced.yaml" --vehicle "$vehicle" \
    --data "$work/ref" --out "$work/results/openloop" --paper "$paper" --jobs 2 || return 1
  regression_run "$work" tuneq "$bin/tuneq" --model "$work/models/reduced.yaml" --sensors "$sensors" --data "$work/ref" \
    --out "$work/models/tuning.yaml" --calibration-every 1 --no-optimise --jobs 2 || return 1
  regression_run "$work" ekf "$bin/ekf-run" "$work/ref" --model "$work/models/reduced.yaml" --tuning "$work/models/tuning.yaml" \
    --paper "$paper" --out "$work/results/baseline" --jobs 2 --quiet || return 1
  regression_run "$work" table "$bin/evaluate" table "$work/results/baseline" --reference "$work/ref" --group-by shape \
    --csv "$work/estimate_groups.csv" || return 1
  {
    # mbsim summary: "<id> <samples> <losses> ..." after its header, before the count line
    awk 'NR > 1 && NF == 7 { printf "reference.%s.contact_losses %.17g\n", $1, $3 }' "$work/logs/summary.out"
    awk '
      # the model file as words: brackets, commas and colons are separators
      { line = $0; gsub(/\[/, " ", line); gsub(/\]/, " ", line); gsub(/[,:]/, " ", line); split(line, word, " ") }
      /^[a-z]/ { in_corners = /^corners:/ }
      /^z_static:/ {
        split("z_CG phi theta z_FL z_FR z_RL z_RR", coordinate, " ")
        for (k = 1; k <= 7; ++k) printf "model.z_static.%s %.17g\n", coordinate[k], word[k + 1]
      }
      in_corners && /^  [A-Z][A-Z]:$/ { corner = word[1] }
      in_corners && /^    (strut_length_static_m|roll_lever_m|pitch_lever_m):/ {
        printf "model.%s.%s %.17g\n", corner, word[1], word[2]
      }
      in_corners && /^    motion_ratio:/ {
        for (k = 0; k < 3; ++k) printf "model.%s.motion_ratio.c%d %.17g\n", corner, k, word[k + 2]
      }' "$work/models/reduced.yaml"
    awk -F, '
      NR == 1 { for (k = 1; k <= NF; ++k) if ($k ~ /_rmse$/) rmse[k] = substr($k, 1, length($k) - 5); next }
      { for (k in rmse) if ($k != "") printf "openloop.%s.%s.rmse %.17g\n", $1, rmse[k], $k }' \
      "$work/results/openloop/runs.csv"
    # columns: estimator,group,variable,runs,mean,std,max,max_abs_mean
    awk -F, 'NR > 1 {
        if ($4 != 1) { print "regression: " FILENAME ": group " $2 " has " $4 " runs, expected 1" > "/dev/stderr"; exit 1 }
        printf "estimate.%s.%s.%s.rmse %.17g\n", $1, $2, $3, $5
      }' "$work/estimate_groups.csv"
  } | LC_ALL=C sort
}

# regression_compare <stored answers> <fresh answers> [--all]: one line per answer that is
# missing on either side or outside the tolerance (with --all: per answer that differs at all),
#   <name>: stored <s> fresh <v> |diff| <d> allowed <rtol |s| + atol> [OUTSIDE]
# and returns 1 when any is missing or outside the tolerance. Comment lines (#) are skipped.
regression_compare() {
  local stored=$1 fresh=$2 all=${3:-}
  awk -v rtol="$RIDESENSE_RTOL" -v atol="$RIDESENSE_ATOL" -v all="$all" '
    function abs(x) { return x < 0 ? -x : x }
    /^#/ || NF == 0 { next }
    FILENAME == ARGV[1] { stored[$1] = $2; next }
    { fresh[$1] = $2 }
    END {
      bad = 0
      for (name in stored) if (!(name in fresh)) { printf "%s: stored %s, missing from the fresh answers OUTSIDE\n", name, stored[name]; bad = 1 }
      for (name in fresh) {
        if (!(name in stored)) { printf "%s: fresh %s, missing from the stored answers OUTSIDE\n", name, fresh[name]; bad = 1; continue }
        s = stored[name] + 0; v = fresh[name] + 0; d = abs(v - s); allowed = rtol * abs(s) + atol
        if (d > allowed) { printf "%s: stored %s fresh %s |diff| %.3g allowed %.3g OUTSIDE\n", name, stored[name], fresh[name], d, allowed; bad = 1 }
        else if (all != "" && stored[name] != fresh[name]) printf "%s: stored %s fresh %s |diff| %.3g allowed %.3g\n", name, stored[name], fresh[name], d, allowed
      }
      exit bad
    }' "$stored" "$fresh" | LC_ALL=C sort
  return "${PIPESTATUS[0]}"
}
