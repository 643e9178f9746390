#!/usr/bin/env bash
# cli_plot: scripts/plot_run.py reads a file `mbsim generate` really wrote (writer and reader
# checked against each other) and rejects an incomplete one with one line and exit 2 (bad input).
# Needs /usr/bin/python3 with h5py, matplotlib and numpy; exits 77 (ctest: skipped) without them.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

if ! have_python_modules h5py matplotlib numpy; then
  echo "SKIPPED: $PY lacks h5py, matplotlib or numpy (scripts/install_deps.sh installs them)"
  exit "$SKIP_CODE"
fi
PLOT=$ROOT/scripts/plot_run.py
[[ -f $PLOT ]] || fail "missing $PLOT"

OUT=$TMP/out
ID=pothole_v7.5_h0.10_l1.00_left   # asymmetric: roll is not zero, all four corners differ
run_capture "$TMP/gen" "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" \
  --sensors "$ROOT/configs/sensors.yaml" --scenarios "$ROOT/scenarios/smoke.yaml" \
  --out "$OUT" --only "$ID" --quiet
expect_rc 0 "$RC" "mbsim generate --only $ID" "$TMP/gen"
expect_contains "$(cat "$TMP/gen/stdout")" "done: 1" "mbsim generate --only $ID"
[[ -f $OUT/$ID.h5 ]] || fail "mbsim generate --only $ID: expected $OUT/$ID.h5, got: $(ls -A "$OUT")"
n=$(count_files "$OUT" '*.h5')
[[ $n == 1 ]] || fail "mbsim generate --only $ID: expected exactly 1 *.h5, found $n: $(ls -A "$OUT")"

PNG=$TMP/$ID.png
run_capture "$TMP/plot" "$PY" "$PLOT" "$OUT/$ID.h5" -o "$PNG"
expect_rc 0 "$RC" "plot_run.py $OUT/$ID.h5 -o $PNG" "$TMP/plot"
[[ -f $PNG ]] || fail "plot_run.py: expected $PNG to exist, it does not"
size=$(stat -c %s "$PNG")
((size > 10240)) || fail "plot_run.py: expected a PNG of more than 10 kB, got $size bytes"
[[ $(head -c 8 "$PNG" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] ||
  fail "plot_run.py: $PNG does not start with the PNG signature"

# Default output name: the reference with .png, beside it.
run_capture "$TMP/plot_default" "$PY" "$PLOT" "$OUT/$ID.h5"
expect_rc 0 "$RC" "plot_run.py $OUT/$ID.h5" "$TMP/plot_default"
[[ -f $OUT/$ID.png ]] || fail "plot_run.py without -o: expected $OUT/$ID.png"

# An incomplete file: a copy whose status says the writer did not finish.
BAD_DIR=$TMP/incomplete
mkdir -p "$BAD_DIR"
BAD=$BAD_DIR/$ID.h5
cp "$OUT/$ID.h5" "$BAD"
"$PY" -c 'import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    f.attrs["status"] = "writing"' "$BAD"
run_capture "$TMP/plot_bad" "$PY" "$PLOT" "$BAD" -o "$TMP/bad.png"
expect_rc 2 "$RC" "plot_run.py on a file with status 'writing'" "$TMP/plot_bad"
lines=$(awk 'END { print NR }' "$TMP/plot_bad/stderr")
[[ $lines == 1 ]] || fail "plot_run.py on an incomplete file: expected one line on stderr, got $lines:"$'\n'"$(cat "$TMP/plot_bad/stderr")"
msg=$(cat "$TMP/plot_bad/stderr")
expect_contains "$msg" "plot_run: $BAD: " "plot_run.py on an incomplete file"
expect_contains "$msg" "writing" "plot_run.py on an incomplete file"
[[ ! -e $TMP/bad.png ]] || fail "plot_run.py on an incomplete file: wrote $TMP/bad.png anyway"

# mbsim summary must not pass that folder either (exit 0 only if every *.h5 is complete).
run_capture "$TMP/summary_bad" "$MBSIM" summary "$BAD_DIR"
[[ $RC != 0 ]] || fail "mbsim summary on a folder with a status='writing' file: expected a non-zero exit, got 0:"$'\n'"$(cat "$TMP/summary_bad/stdout")"
expect_contains "$(cat "$TMP/summary_bad/stdout")" "1 unreadable or incomplete" "mbsim summary on an incomplete file"

echo "cli_plot: ok (PNG $size bytes)"
