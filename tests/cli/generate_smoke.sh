#!/usr/bin/env bash
# cli_generate_smoke: `mbsim generate` on scenarios/smoke.yaml (3 short runs): files written
# crash-safely, up-to-date files skipped, --force and a changed noise scale regenerate, and the
# files hold what docs/hdf5.md says (checked with /usr/bin/python3 + h5py when available).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"

OUT=$TMP/out
gen() {
  run_capture "$TMP/run" "$MBSIM" generate --vehicle "$ROOT/configs/vehicle.yaml" \
    --sensors "$ROOT/configs/sensors.yaml" --scenarios "$ROOT/scenarios/smoke.yaml" \
    --out "$OUT" --jobs 2 --quiet "$@"
  expect_rc 0 "$RC" "mbsim generate smoke.yaml $*" "$TMP/run"
  SUMMARY=$(cat "$TMP/run/stdout")
}

expect_files() {
  local h5 tmp
  h5=$(count_files "$OUT" '*.h5')
  tmp=$(count_files "$OUT" '*.tmp')
  [[ $h5 == 3 ]] || fail "$1: expected 3 *.h5 files in $OUT, found $h5: $(ls -A "$OUT")"
  [[ $tmp == 0 ]] || fail "$1: expected no *.tmp files in $OUT, found $tmp: $(ls -A "$OUT")"
  local id
  for id in bump_v10.0_h0.05_l1.00_both pothole_v7.5_h0.10_l1.00_left flat_v5.0; do
    [[ -f $OUT/$id.h5 ]] || fail "$1: expected $OUT/$id.h5 (scenario id of smoke.yaml), got: $(ls -A "$OUT")"
  done
}

note "first run"
gen
expect_contains "$SUMMARY" "done: 3" "first run summary"
expect_contains "$SUMMARY" "failed: 0" "first run summary"
expect_files "first run"

run_capture "$TMP/summary" "$MBSIM" summary "$OUT"
expect_rc 0 "$RC" "mbsim summary $OUT" "$TMP/summary"
expect_contains "$(cat "$TMP/summary/stdout")" "3 file(s), 0 unreadable or incomplete" "mbsim summary"

note "rerun: everything up to date"
inode_before=$(stat -c '%i %Y' "$OUT"/*.h5)
declare -A inode_of
for f in "$OUT"/*.h5; do inode_of[$f]=$(stat -c '%i' "$f"); done
gen
expect_contains "$SUMMARY" "skipped: 3" "rerun summary"
expect_contains "$SUMMARY" "done: 0" "rerun summary"
[[ $(stat -c '%i %Y' "$OUT"/*.h5) == "$inode_before" ]] || fail "rerun: skipped files were rewritten"

note "--force"
gen --force
expect_contains "$SUMMARY" "done: 3" "--force summary"
expect_files "--force"
# A rewrite goes through <id>.h5.tmp and a rename, so each file is a new inode (the old one is
# freed only by that file's own rename, so a file cannot get its own old inode back).
for f in "$OUT"/*.h5; do
  [[ ${inode_of[$f]} != "$(stat -c '%i' "$f")" ]] || fail "--force: $f was not rewritten (same inode)"
done

note "--gyroscope-noise-scale 0.5: a different input, so regenerated"
gen --gyroscope-noise-scale 0.5
expect_contains "$SUMMARY" "done: 3" "--gyroscope-noise-scale 0.5 summary"
expect_files "--gyroscope-noise-scale 0.5"
gen --gyroscope-noise-scale 0.5
expect_contains "$SUMMARY" "skipped: 3" "second run with --gyroscope-noise-scale 0.5"

run_capture "$TMP/summary" "$MBSIM" summary "$OUT"
expect_rc 0 "$RC" "mbsim summary $OUT after regeneration" "$TMP/summary"

# mbsim summary exits 0 only if every *.h5 is complete and readable: a truncated copy fails it.
mkdir -p "$TMP/truncated"
f=$OUT/flat_v5.0.h5
head -c $(($(stat -c %s "$f") / 2)) "$f" >"$TMP/truncated/flat_v5.0.h5"
cp "$OUT/bump_v10.0_h0.05_l1.00_both.h5" "$TMP/truncated/"
run_capture "$TMP/summary_trunc" "$MBSIM" summary "$TMP/truncated"
[[ $RC != 0 ]] || fail "mbsim summary on a folder with a truncated *.h5: expected a non-zero exit, got 0"
expect_contains "$(cat "$TMP/summary_trunc/stdout")" "2 file(s), 1 unreadable or incomplete" \
  "mbsim summary on a truncated file"

if ! have_python_modules h5py numpy; then
  echo "NOTE: $PY with h5py and numpy not available: file contents not checked (SKIPPED part)"
  echo "cli_generate_smoke: ok (without the h5py checks)"
  exit 0
fi

note "file contents (h5py)"
gyro_sigma=$(sed -n -E 's/.*noise_std_radps: *([0-9.eE+-]+).*/\1/p' "$ROOT/configs/sensors.yaml")
[[ $gyro_sigma =~ ^[0-9.eE+-]+$ ]] || fail "test setup: no gyroscope noise_std_radps in configs/sensors.yaml"
"$PY" - "$OUT" "$gyro_sigma" <<'PYEOF'
import sys
from pathlib import Path

import h5py
import numpy as np

out, gyro_sigma = Path(sys.argv[1]), float(sys.argv[2])
scale = 0.5
errors = []


def text(v):
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
    return v.decode() if isinstance(v, (bytes, np.bytes_)) else str(v)


for path in sorted(out.glob("*.h5")):
    with h5py.File(path, "r") as f:
        where = path.name
        status = text(f.attrs.get("status", "<missing>"))
        if status != "complete":
            errors.append(f"{where}: root attribute status: expected 'complete', got {status!r}")
        sid = text(f.attrs.get("scenario_id", "<missing>"))
        if sid != path.stem:
            errors.append(f"{where}: scenario_id: expected {path.stem!r}, got {sid!r}")
        z = f["truth/z"]
        time = f["truth/time"][...]
        if z.ndim != 2 or z.shape[1] != 7 or z.shape[0] < 2:
            errors.append(f"{where}: /truth/z: expected shape [N, 7], got {z.shape}")
        if z.shape[0] != time.shape[0]:
            errors.append(f"{where}: /truth/z has {z.shape[0]} rows, /truth/time {time.shape[0]}")
        columns = [text(c) for c in np.atleast_1d(z.attrs.get("columns", []))]
        if "theta" not in columns:
            errors.append(f"{where}: /truth/z columns: expected 'theta' among them, got {columns}")
        noisy = f["sensors/gyroscope"][...]
        clean = f["sensors/gyroscope_clean"][...]
        if noisy.shape != clean.shape or noisy.ndim != 2 or noisy.shape[1] != 3:
            errors.append(f"{where}: gyroscope {noisy.shape} vs gyroscope_clean {clean.shape}: "
                          "expected equal shapes [M, 3]")
            continue
        std = float(np.std(noisy - clean))
        want = scale * gyro_sigma
        ok = abs(std - want) <= 0.2 * want
        print(f"{where}: {z.shape[0]} truth rows, gyroscope noise std {std:.5f} rad/s "
              f"(expected {want:.5f} +- 20 %){'' if ok else '  <-- WRONG'}")
        if not ok:
            errors.append(f"{where}: std(gyroscope - gyroscope_clean): expected {want:.5f} rad/s "
                          f"+- 20 % (--gyroscope-noise-scale {scale} x {gyro_sigma}), got {std:.5f}")
for e in errors:
    print("FAIL: generate_smoke: " + e, file=sys.stderr)
sys.exit(1 if errors else 0)
PYEOF

echo "cli_generate_smoke: ok"
