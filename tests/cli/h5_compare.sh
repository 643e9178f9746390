# shellcheck shell=bash
# Comparison helpers for the HDF5 outputs of the command-line tests. Sourced after common.sh,
# never run by ctest itself:
#
#   source "$(dirname "${BASH_SOURCE[0]}")/h5_compare.sh"
#
# Files of the same inputs must be bitwise equal except for documented run-dependent attributes.
# The only one today is `/solver` `wall_time_s` of reference files (`mbsim generate`); estimate
# files (`ekf-run`) and the YAML outputs of `fitmodel fit` and `tuneq` have none and are compared
# with `cmp`. docs/testing.md, "Crash safety and determinism".
#
#   same_reference_file <a> <b> [<what>]   fail unless a and b are the same reference file up to
#                                          /solver@wall_time_s
#   h5_differences <a> <b> [<obj>@<attr>...]  (needs h5py) prints every difference of structure,
#                                          dataset (type, shape, filters, bytes) and attribute
#                                          (type, bytes), except the listed attributes; status 1
#                                          if there is any
#   differ_in_one_double <a> <b>           true if a and b have equal sizes and differ in at
#                                          most 8 consecutive bytes (the fallback without h5py)

# Attributes that legitimately differ between two runs on the same inputs.
# shellcheck disable=SC2034  # read by the scripts that source this file
readonly REFERENCE_RUN_DEPENDENT=(/solver@wall_time_s)

h5_differences() {
  local a=$1 b=$2
  shift 2
  "$PY" - "$a" "$b" "$@" <<'PYEOF'
import sys

import h5py
import numpy as np

a_path, b_path, ignored = sys.argv[1], sys.argv[2], set(sys.argv[3:])
diffs = []


def value_bytes(v):
    """A canonical, exact form of an attribute or dataset value (bit patterns for numbers)."""
    arr = np.asarray(v)
    if arr.dtype.kind == "O" or arr.dtype.kind in "SU":
        return ("str", arr.shape, [x.decode() if isinstance(x, bytes) else str(x) for x in arr.ravel()])
    return (arr.dtype.str, arr.shape, arr.tobytes())


def objects(f):
    out = {"/": f}
    f.visititems(lambda name, obj: out.__setitem__("/" + name, obj))
    return out


with h5py.File(a_path, "r") as fa, h5py.File(b_path, "r") as fb:
    oa, ob = objects(fa), objects(fb)
    for name in sorted(set(oa) ^ set(ob)):
        diffs.append(f"{name}: only in {'the first' if name in oa else 'the second'} file")
    for name in sorted(set(oa) & set(ob)):
        x, y = oa[name], ob[name]
        if type(x) is not type(y):
            diffs.append(f"{name}: {type(x).__name__} vs {type(y).__name__}")
            continue
        if isinstance(x, h5py.Dataset):
            for prop in ("dtype", "shape", "chunks", "compression", "compression_opts", "shuffle", "fletcher32"):
                if getattr(x, prop) != getattr(y, prop):
                    diffs.append(f"{name}: {prop} {getattr(x, prop)} vs {getattr(y, prop)}")
            if x.shape == y.shape and x.dtype == y.dtype and value_bytes(x[()]) != value_bytes(y[()]):
                diffs.append(f"{name}: data differ")
        ka, kb = set(x.attrs.keys()), set(y.attrs.keys())
        for k in sorted(ka ^ kb):
            diffs.append(f"{name}@{k}: only in {'the first' if k in ka else 'the second'} file")
        for k in sorted(ka & kb):
            if f"{name}@{k}" in ignored:
                continue
            va, vb = value_bytes(x.attrs[k]), value_bytes(y.attrs[k])
            if va != vb:
                diffs.append(f"{name}@{k}: {x.attrs[k]!r} vs {y.attrs[k]!r}")
for d in diffs[:20]:
    print(d)
if len(diffs) > 20:
    print(f"... and {len(diffs) - 20} more")
sys.exit(1 if diffs else 0)
PYEOF
}

differ_in_one_double() {
  [[ $(stat -c %s "$1") == "$(stat -c %s "$2")" ]] || return 1
  # cmp -l prints one line per differing byte: 1-based offset, octal values.
  # (cmp exits 1 when the files differ: not a failure of the pipeline under pipefail)
  { cmp -l "$1" "$2" || true; } | awk 'NR == 1 { first = $1 } { last = $1; n++ } END { exit (n == 0 || last - first < 8) ? 0 : 1 }'
}

H5_COMPARE_NOTED=0
same_reference_file() {
  local a=$1 b=$2 what=${3:-reference file}
  if have_python_modules h5py numpy; then
    local out
    out=$(h5_differences "$a" "$b" "${REFERENCE_RUN_DEPENDENT[@]}") ||
      fail "$what: $a and $b differ (other than ${REFERENCE_RUN_DEPENDENT[*]}):"$'\n'"$out"
  else
    if ((H5_COMPARE_NOTED == 0)); then
      echo "NOTE: $PY with h5py not available: reference files compared byte by byte, allowing" \
        "one differing float64 (the wall time)"
      H5_COMPARE_NOTED=1
    fi
    differ_in_one_double "$a" "$b" ||
      fail "$what: $a and $b differ in more than the 8 bytes of one float64 (cmp -l: $(cmp -l "$a" "$b" | wc -l) bytes)"
  fi
}
