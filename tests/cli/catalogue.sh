#!/usr/bin/env bash
# shellcheck disable=SC2086,SC2206  # fixture paths ($V, $M, $REF, $ID, ...) are fixed words without spaces
# cli_catalogue: one check per entry of docs/bad_inputs.md, the bad-input catalogue of every tool
# and script. Each entry runs one command on one broken input and checks its exit status (2 for
# bad input, 1 for a write that fails), that stderr is exactly one line "<tool>: ..." naming the
# file, the place (line/key/object/flag) and the value, and that no partial output was left in the
# output folder (no new, changed or removed file there, no *.tmp). Entries marked gap=G<n> are the
# catalogue's "Known gaps": they are reported with known_bug (failing only with
# RIDESENSE_CLI_STRICT=1); when such an entry passes, a note says the gap looks fixed.
#
# Inputs are small: a 1-run 1 s dataset (mbsim generate), a model (fitmodel fit), a tuning
# (tuneq --calibration-every 1 --no-optimise), its estimates (ekf-run), open-loop files
# (fitmodel openloop) and sensor logs (mbsim export-log: CSV, .mat, .h5). HDF5 files are broken
# with head -c (truncated), cp (foreign) and /usr/bin/python3 + h5py (incomplete, wrong shapes;
# skipped with a note without h5py).
# Entries run CATALOGUE_JOBS (8) at once, each with its own output folder, and are checked in
# order once all have finished. CATALOGUE_TSV=<file> also writes one tab-separated row per entry
# (id, what, command, exit status, stderr, gap); tests/cli/data/catalogue/tsv_to_md.py turns them
# into the tables of docs/bad_inputs.md.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$@"
BIN=$(dirname "$MBSIM")
SCRIPTS=$ROOT/scripts
cd "$TMP"
T0=$SECONDS
mkdir runs
TSV=${CATALOGUE_TSV:-}
[[ -z $TSV ]] || : >"$TSV"

# --- the entry checker --------------------------------------------------------------------------

# snapshot <dir>: checksum and name of every file under <dir> (nothing if it does not exist).
snapshot() {
  [[ -d $1 ]] || return 0
  find "$1" \( -type f -o -type l \) -print0 | sort -z | xargs -0 -r md5sum
  find "$1" -type p -printf 'fifo %p\n'
}

# run_fsize <base> <blocks> <cmd...>: runs <cmd> with stdout in <base>.stdout, stderr in
# <base>.stderr and its exit status in RC, under `ulimit -f <blocks>` (1 KiB blocks) and
# SIGXFSZ ignored, so that a write beyond the limit fails with EFBIG ("File too large"), as on a
# full disk. stdout and stderr go through pipes (not limited), the tool's files do not.
run_fsize() {
  local base=$1 blocks=$2
  shift 2
  {
    {
      local status=0
      (trap '' XFSZ; ulimit -f "$blocks"; exec "$@") || status=$?
      echo "$status" >"$base.rc"
    } 2>&1 1>&3 | cat >"$base.stderr"
  } 3>&1 | cat >"$base.stdout"
  RC=$(<"$base.rc")
}

# show_cmd <cmd...>: the command as a user would type it from the test folder (printed), and in
# SHOWN (show_cmd_v: only in SHOWN, without a fork).
show_cmd() {
  show_cmd_v "$@"
  printf '%s' "$SHOWN"
}
show_cmd_v() {
  local out="" a
  for a in "$@"; do
    a=${a#"$BIN"/}
    a=${a/#"$SCRIPTS"\//scripts\/}
    [[ $a == "$PY" ]] && a=python3
    [[ $a == "$ROOT/configs/"* ]] && a=configs/${a#"$ROOT"/configs/}
    if [[ $a == "$BIN" ]]; then
      # shellcheck disable=SC2016  # the text $BIN, not its value
      a='$BIN'
    elif [[ -z $a || $a == *[[:space:]\'\"\|\;\&\<\>\(\)\$\*\?]* ]]; then
      a="'${a//\'/\'\\\'\'}'"
    fi
    out+="${out:+ }$a"
  done
  SHOWN=$out
}

N_ENTRIES=0 N_PASSED=0 N_GAPS=0 N_SKIPPED=0
JOBS=${CATALOGUE_JOBS:-8}  # entries run at once (their outputs are separate; checked in order)
RUNNING=0
ORDER=()
declare -A PID_ID=() W_EXIT=()
declare -A SEEN_IDS=() W_WHAT=() W_RC=() W_FILE=() W_PLACE=() W_VALUE=() W_OUT=() W_GAP=() W_PREFIX=() \
  W_STREAM=() W_BEFORE=() W_CMD=() W_LIMIT=() W_STDIN=()

# E key=value... -- <cmd...>: starts one entry (in the background, at most JOBS at once); `check_all`
# checks the started entries in order.
#   id=     entry id of docs/bad_inputs.md (unique)          what=   one line on what is broken
#   rc=     expected exit status (default 2)                  out=    output folder to check
#   file=   text the line must contain (the file, or -)       place=  key / object / flag (or -)
#   value=  the value as shown (or -)                         gap=    G<n>[,G<m>] known gap(s)
#   prefix= start of the line (default "<basename of cmd>: ") needs=  h5py | plots | perturb | nobody
#   limit=  ulimit -f blocks (simulated full disk)           stream= stderr (default) | stdout
#           (stdout: a report tool; the line is the stdout line naming the file, stderr empty)
#   stdin=  file the command reads on stdin (default /dev/null; ekf-run --stream)
E() {
  local id="" what="" rc=2 file=- place=- value=- out="" gap="" prefix="" needs="" limit="" stream=stderr stdin=/dev/null
  while (($#)) && [[ $1 != -- ]]; do
    case $1 in
      id=* | what=* | rc=* | file=* | place=* | value=* | out=* | gap=* | prefix=* | needs=* | limit=* | stream=* | stdin=*)
        local "${1%%=*}=${1#*=}" ;;
      *) fail "test bug: E $id: unknown argument '$1'" ;;
    esac
    shift
  done
  [[ ${1:-} == -- && $# -ge 2 ]] || fail "test bug: E $id: no command after --"
  shift
  [[ -n $id && -z ${SEEN_IDS[$id]:-} ]] || fail "test bug: entry id '$id' empty or used twice"
  SEEN_IDS[$id]=1
  N_ENTRIES=$((N_ENTRIES + 1))
  local need
  for need in ${needs//,/ }; do
    if [[ ${HAVE[$need]:-0} != 1 ]]; then
      N_SKIPPED=$((N_SKIPPED + 1))
      note "$id: SKIPPED ($what): ${WHY_NOT[$need]}"
      [[ -z $TSV ]] || printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$id" "$what" "$(show_cmd "$@")" "skipped" "${WHY_NOT[$need]}" "$gap" >>"$TSV"
      return 0
    fi
  done
  ORDER+=("$id")
  W_WHAT[$id]=$what W_RC[$id]=$rc W_FILE[$id]=$file W_PLACE[$id]=$place W_VALUE[$id]=$value
  W_OUT[$id]=$out W_GAP[$id]=$gap W_PREFIX[$id]=${prefix:-"${1##*/}: "} W_STREAM[$id]=$stream
  W_LIMIT[$id]=$limit W_STDIN[$id]=$stdin
  printf -v "W_CMD[$id]" '%q ' "$@"
  # The output folder's snapshot is taken only if it exists (most entries name a folder that must
  # not appear), to keep the forks per entry few.
  W_BEFORE[$id]=""
  [[ -n $out && -e $out ]] && W_BEFORE[$id]=$(snapshot "$out")
  ((RUNNING < JOBS)) || reap
  local dir=runs/$id
  if [[ -n $limit ]]; then
    (run_fsize "$dir" "$limit" "$@"; exit "$RC") &
  else
    "$@" <"$stdin" >"$dir.stdout" 2>"$dir.stderr" &
  fi
  PID_ID[$!]=$id
  RUNNING=$((RUNNING + 1))
}

# reap: waits for one started entry and keeps its exit status (wait -n -p: bash >= 5.1).
reap() {
  local pid="" status=0
  wait -n -p pid || status=$?
  [[ -n $pid && -n ${PID_ID[$pid]:-} ]] || fail "test bug: wait -n returned $status without a known job"
  W_EXIT[${PID_ID[$pid]}]=$status
  unset "PID_ID[$pid]"
  RUNNING=$((RUNNING - 1))
}

# check <id>: the checks of one finished entry; known_bug for a listed gap, else fail.
check() {
  local id=$1 dir=runs/$1 RC
  local rc=${W_RC[$1]} file=${W_FILE[$1]} place=${W_PLACE[$1]} value=${W_VALUE[$1]} out=${W_OUT[$1]}
  local gap=${W_GAP[$1]} prefix=${W_PREFIX[$1]} stream=${W_STREAM[$1]} what=${W_WHAT[$1]}
  local -a cmd
  eval "cmd=(${W_CMD[$1]})"
  RC=${W_EXIT[$1]}
  local problems=() msg lines needle err=()
  [[ $RC == "$rc" ]] || problems+=("exit status $RC, expected $rc")
  mapfile -t err <"$dir.stderr"
  lines=${#err[@]}
  if [[ $stream == stderr ]]; then
    msg=${err[0]:-}
    [[ $lines == 1 ]] || problems+=("$lines lines on stderr, expected 1")
    [[ $msg == "$prefix"* ]] || problems+=("the line does not start with '$prefix'")
  else
    msg=$(grep -m1 -F -- "$file" "$dir.stdout" || true)
    [[ $lines == 0 ]] || problems+=("$lines lines on stderr, expected none (the report is on stdout)")
    [[ -n $msg ]] || problems+=("no stdout line names $file")
  fi
  for needle in "$file" "$place" "$value"; do
    [[ $needle == - || $msg == *"$needle"* ]] || problems+=("the line does not contain '$needle'")
  done
  if [[ -n $out && -e $out ]]; then
    local after before=${W_BEFORE[$1]}
    after=$(snapshot "$out")
    if [[ $after != "$before" ]]; then
      problems+=("partial output in $out: $({ diff <(echo "$before") <(echo "$after") || true; } | sed -n 's/^\([<>]\) [0-9a-f]*  /\1 /p; s/^\([<>]\) fifo /\1 fifo /p' | tr '\n' ' ')")
    fi
  fi
  if [[ -n $TSV ]]; then
    local shown_msg
    if [[ $stream == stdout ]]; then
      shown_msg="(stdout) $msg"
    else
      shown_msg=$(head -c 3000 "$dir.stderr" | sed 's/\t/ /g' | awk 'NR > 1 { printf "⏎" } { printf "%s", $0 }')
    fi
    show_cmd_v "${cmd[@]}"
    [[ -z ${W_LIMIT[$1]} ]] || SHOWN="(trap '' XFSZ; ulimit -f ${W_LIMIT[$1]}; exec $SHOWN)"
    [[ ${W_STDIN[$1]} == /dev/null ]] || SHOWN+=" < ${W_STDIN[$1]}"
    printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$id" "$what" "$SHOWN" "$RC" "$shown_msg" "$gap" >>"$TSV"
  fi
  if ((${#problems[@]})); then
    local detail why shown_err
    printf -v why '%s; ' "${problems[@]}"
    printf -v shown_err '%s|' "${err[@]}"
    show_cmd_v "${cmd[@]}"
    [[ ${W_STDIN[$1]} == /dev/null ]] || SHOWN+=" < ${W_STDIN[$1]}"
    detail="$id ($what): ${why%; }; command: $SHOWN; exit $RC; stderr: ${shown_err:0:700}"
    [[ $stream == stdout ]] && detail+="; stdout: $(head -c 400 "$dir.stdout" | tr '\n' '|')"
    if [[ -n $gap ]]; then
      N_GAPS=$((N_GAPS + 1))
      known_bug "$gap, docs/bad_inputs.md: $detail"
    else
      fail "$detail"
    fi
  else
    N_PASSED=$((N_PASSED + 1))
    [[ -z $gap ]] || note "$id: known gap $gap no longer shows: update docs/bad_inputs.md and drop gap=$gap here"
  fi
}

# check_all: waits for the started entries and checks them in order.
check_all() {
  note "all entries started after $((SECONDS - T0)) s; waiting for the last ones"
  while ((RUNNING)); do reap; done
  note "all entries finished after $((SECONDS - T0)) s; checking them"
  local id
  for id in "${ORDER[@]}"; do check "$id"; done
  ORDER=()
}

# mk <dest> <src> <sed args...>: a broken copy of <src>; fails if sed changed nothing.
mk() {
  local dest=$1 src=$2
  shift 2
  sed "$@" "$src" >"$dest"
  if cmp -s "$src" "$dest"; then fail "test setup: sed $* did not change $src (did the file change?)"; fi
}

# --- fixtures -----------------------------------------------------------------------------------
mkdir -p cfg in
cp "$ROOT/configs/vehicle.yaml" "$ROOT/configs/vehicle_tangential.yaml" "$ROOT/configs/sensors.yaml" \
  "$ROOT/configs/paper_tables.yaml" cfg/
V=cfg/vehicle.yaml VT=cfg/vehicle_tangential.yaml S=cfg/sensors.yaml P=cfg/paper_tables.yaml
cat >cfg/scn.yaml <<'YAML'
format: ridesense-scenarios
version: 1
defaults: {obstacle_time_s: 0.3, duration_s: 1.0}
runs:
  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 0.50, side: left}
YAML
SCN=cfg/scn.yaml
ID=bump_v10.0_h0.05_l0.50_left
run_capture setup/gen "$MBSIM" generate --vehicle $V --sensors $S --scenarios $SCN --out ref --quiet --jobs 1
expect_rc 0 "$RC" "setup: mbsim generate" setup/gen
run_capture setup/fit "$BIN/fitmodel" fit --vehicle $V --out models/reduced.yaml --samples ''
expect_rc 0 "$RC" "setup: fitmodel fit" setup/fit
M=models/reduced.yaml
run_capture setup/tune "$BIN/tuneq" --model $M --sensors $S --data ref --out models/tuning.yaml \
  --calibration-every 1 --no-optimise --jobs 1
expect_rc 0 "$RC" "setup: tuneq" setup/tune
T=models/tuning.yaml
run_capture setup/ekf "$BIN/ekf-run" ref --model $M --tuning $T --paper $P --out res/baseline --jobs 1 --quiet
expect_rc 0 "$RC" "setup: ekf-run" setup/ekf
run_capture setup/ol "$BIN/fitmodel" openloop --model $M --vehicle $V --data ref --out res/openloop --paper $P --jobs 1
expect_rc 0 "$RC" "setup: fitmodel openloop" setup/ol
REF=ref/$ID.h5 EST=res/baseline/imu/$ID.h5 OLF=res/openloop/$ID.h5
for f in $REF $EST $OLF; do [[ -s $f ]] || fail "setup: $f was not written"; done
# a model fitted to another vehicle text (one more comment line: another hash)
{ echo "# the same vehicle, another text"; cat $V; } >cfg/vehicle_other.yaml
run_capture setup/fit2 "$BIN/fitmodel" fit --vehicle cfg/vehicle_other.yaml --out models/reduced_other.yaml --samples ''
expect_rc 0 "$RC" "setup: fitmodel fit (other vehicle)" setup/fit2
mkdir -p empty_folder
echo "not a folder" >a_file

note "fixtures made in $((SECONDS - T0)) s"
declare -A HAVE=() WHY_NOT=()
HAVE[h5py]=0 WHY_NOT[h5py]="needs $PY with h5py and numpy to craft the HDF5 file"
HAVE[plots]=0 WHY_NOT[plots]="needs $PY with h5py, numpy and matplotlib (the plot scripts)"
# find_spec looks the modules up without importing them (an import of matplotlib takes seconds)
modules=""
if [[ -x $PY ]]; then
  modules=$("$PY" -c 'import importlib.util as u
print(" ".join(m for m in ("h5py", "numpy", "matplotlib") if u.find_spec(m)))' 2>/dev/null || true)
fi
[[ " $modules " == *" h5py "* && " $modules " == *" numpy "* ]] && HAVE[h5py]=1
[[ ${HAVE[h5py]} == 1 && " $modules " == *" matplotlib "* ]] && HAVE[plots]=1
HAVE[perturb]=0 WHY_NOT[perturb]="this mbsim has no 'perturb' subcommand yet"
"$MBSIM" perturb --help >/dev/null 2>&1 && HAVE[perturb]=1

# --- 1. vehicle file (ridesense-vehicle) --------------------------------------------------------
line() { grep -n -m1 -E -- "$2" "$1" | cut -d: -f1; }
mk in/v_malformed.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: 1450/'
E id=V01 what="malformed YAML (a comma missing in a flow map)" file=in/v_malformed.yaml: place="(document): invalid YAML" value=- \
  -- "$MBSIM" static --vehicle in/v_malformed.yaml
mk in/v_tab.yaml $V -e 's/^name: /\tname: /'
E id=V02 what="a tab in the indentation" file=in/v_tab.yaml: place="(document): invalid YAML" value='\tname' \
  -- "$MBSIM" static --vehicle in/v_tab.yaml
head -c 1700 $V >in/v_truncated.yaml
E id=V03 what="truncated file (head -c 1700: the cut falls in a key)" file=in/v_truncated.yaml: place=front.hardpoints_mm.tierod_oute value="got tierod_oute" \
  -- "$MBSIM" static --vehicle in/v_truncated.yaml
: >in/v_empty.yaml
E id=V04 what="empty file" file=in/v_empty.yaml: place="(document): empty document" value=- \
  -- "$MBSIM" static --vehicle in/v_empty.yaml
{ cat $V; echo "---"; echo "name: second"; } >in/v_two_docs.yaml
E id=V05 what="two YAML documents" file=in/v_two_docs.yaml: place="(document): more than one YAML document" value="got 2 documents" \
  -- "$MBSIM" static --vehicle in/v_two_docs.yaml
printf -- '- 1\n- 2\n' >in/v_sequence.yaml
E id=V06 what="a sequence, not a map" file=in/v_sequence.yaml: place="(document): not a map" value="got a sequence of 2 items" \
  -- "$MBSIM" static --vehicle in/v_sequence.yaml
mk in/v_unknown_key.yaml $V -e '/^gravity_mps2:/a gravity_mps: 9.81'
E id=V07 what="unknown key (typo of gravity_mps2)" file=in/v_unknown_key.yaml: place="gravity_mps: unknown key" value="got gravity_mps" \
  -- "$MBSIM" static --vehicle in/v_unknown_key.yaml
mk in/v_unknown_nested.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: 1450, colour: red,/'
E id=V08 what="unknown key in a nested map" file=in/v_unknown_nested.yaml: place="chassis.colour: unknown key" value="got colour" out=out/V08 \
  -- "$BIN/fitmodel" fit --vehicle in/v_unknown_nested.yaml --out out/V08/m.yaml --samples ''
mk in/v_duplicate_key.yaml $V -e '/^name:/a name: other_name'
E id=V09 what="duplicate key" file=in/v_duplicate_key.yaml:$(($(line $V '^name:') + 1)): place="name: duplicate key" value="got name again" \
  -- "$MBSIM" static --vehicle in/v_duplicate_key.yaml
mk in/v_missing_key.yaml $V -e '/^hardpoint_frame:/d'
E id=V10 what="missing key" file=in/v_missing_key.yaml: place="hardpoint_frame: missing required key" value="got nothing" \
  -- "$MBSIM" static --vehicle in/v_missing_key.yaml
mk in/v_word.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: heavy,/'
E id=V11 what="a word where a number is expected" file=in/v_word.yaml: place="chassis.mass_kg: not a number" value="got heavy" \
  -- "$MBSIM" static --vehicle in/v_word.yaml
mk in/v_scalar_vector.yaml $V -e 's/inertia_kgm2: \[200, 500, 600\]/inertia_kgm2: 200/'
E id=V12 what="a number where a vector is expected" file=in/v_scalar_vector.yaml: place=chassis.inertia_kgm2 value="got 200" \
  -- "$MBSIM" static --vehicle in/v_scalar_vector.yaml
mk in/v_short_vector.yaml $V -e 's/inertia_kgm2: \[200, 500, 600\]/inertia_kgm2: [200, 500]/'
E id=V13 what="a vector of 2 numbers" file=in/v_short_vector.yaml: place="chassis.inertia_kgm2: wrong number of items" value="got a sequence of 2 items" \
  -- "$MBSIM" static --vehicle in/v_short_vector.yaml
mk in/v_quoted.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: "1450",/'
E id=V14 what="a quoted number (a string)" file=in/v_quoted.yaml: place="chassis.mass_kg: not a number" value='got "1450"' \
  -- "$MBSIM" static --vehicle in/v_quoted.yaml
n=$(grep -n -E '^  tyre: \{stiffness_npm: ' $V | tail -n1 | cut -d: -f1)
mk in/v_yes_number.yaml $V -e "${n}s/stiffness_npm: [0-9.]*/stiffness_npm: yes/"
E id=V15 what="YAML 1.1 boolean 'yes' for a number" file=in/v_yes_number.yaml:$n: place=rear.tyre.stiffness_npm value="got yes" \
  -- "$MBSIM" static --vehicle in/v_yes_number.yaml
mk in/v_off_choice.yaml $V -e 's/^hardpoint_frame: .*/hardpoint_frame: off/'
E id=V16 what="YAML 1.1 boolean 'off' for a choice" file=in/v_off_choice.yaml: place="hardpoint_frame: not an allowed value" value="got off" \
  -- "$MBSIM" static --vehicle in/v_off_choice.yaml
mk in/v_yes_string.yaml $V -e 's/^name: .*/name: yes/'
E id=V17 what="YAML 1.1 boolean 'yes' for a string (name)" file=in/v_yes_string.yaml: place=name value="got yes" \
  -- "$MBSIM" static --vehicle in/v_yes_string.yaml
mk in/v_nan.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: .nan,/'
E id=V18 what=".nan" file=in/v_nan.yaml: place="chassis.mass_kg: not finite" value="got .nan" \
  -- "$MBSIM" static --vehicle in/v_nan.yaml
mk in/v_inf.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: .inf,/'
E id=V19 what=".inf" file=in/v_inf.yaml: place="chassis.mass_kg: not finite" value="got .inf" out=out/V19 \
  -- "$MBSIM" generate --vehicle in/v_inf.yaml --sensors $S --scenarios $SCN --out out/V19 --quiet
mk in/v_1e999.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: 1e999,/'
E id=V20 what="1e999 (overflows to infinity)" file=in/v_1e999.yaml: place="chassis.mass_kg: out of range" value="got 1e999" \
  -- "$MBSIM" static --vehicle in/v_1e999.yaml
mk in/v_zero_mass.yaml $V -e 's/^chassis: {mass_kg: 1450,/chassis: {mass_kg: 0,/'
E id=V21 what="zero mass" file=in/v_zero_mass.yaml: place="chassis.mass_kg: must be > 0" value="got 0" \
  -- "$MBSIM" static --vehicle in/v_zero_mass.yaml
mk in/v_negative_mass.yaml $V -e '0,/suspension_body: {mass_kg: 6.5,/s//suspension_body: {mass_kg: -6.5,/'
E id=V22 what="negative mass" file=in/v_negative_mass.yaml: place="front.suspension_body.mass_kg: must be > 0" value="got -6.5" out=out/V22 \
  -- "$BIN/fitmodel" fit --vehicle in/v_negative_mass.yaml --out out/V22/m.yaml --samples ''
mk in/v_zero_stiffness.yaml $V -e '0,/spring: {stiffness_npm: [0-9.]*/s//spring: {stiffness_npm: 0/'
E id=V23 what="zero spring stiffness" file=in/v_zero_stiffness.yaml: place="front.spring.stiffness_npm: must be > 0" value="got 0" \
  -- "$MBSIM" static --vehicle in/v_zero_stiffness.yaml
mk in/v_negative_damping.yaml $V -e '0,/damping_nspm: 3000/s//damping_nspm: -3000/'
E id=V24 what="negative damping" file=in/v_negative_damping.yaml: place="front.spring.damping_nspm: must be >= 0" value="got -3000" \
  -- "$MBSIM" static --vehicle in/v_negative_damping.yaml
mk in/v_zero_gravity.yaml $V -e 's/^gravity_mps2: .*/gravity_mps2: 0/'
E id=V25 what="zero gravity" file=in/v_zero_gravity.yaml: place="gravity_mps2: must be > 0" value="got 0" \
  -- "$MBSIM" static --vehicle in/v_zero_gravity.yaml
mk in/v_zero_radius.yaml $V -e '0,/unloaded_radius_m: 0.3/s//unloaded_radius_m: 0/'
E id=V26 what="zero tyre radius" file=in/v_zero_radius.yaml: place="front.tyre.unloaded_radius_m: must be > 0" value="got 0" \
  -- "$MBSIM" static --vehicle in/v_zero_radius.yaml
mk in/v_negative_length.yaml $V -e 's/natural_length_m: 0.6215/natural_length_m: -0.6/'
E id=V27 what="negative spring natural length" file=in/v_negative_length.yaml: place="front.spring.natural_length_m: must be > 0" value="got -0.6" \
  -- "$MBSIM" static --vehicle in/v_negative_length.yaml
mk in/v_triangle.yaml $V -e 's/inertia_kgm2: \[200, 500, 600\]/inertia_kgm2: [200, 500, 1000]/'
E id=V28 what="principal moments violate the triangle inequality" file=in/v_triangle.yaml: place=chassis.inertia_kgm2 value="got [200, 500, 1000]" \
  -- "$MBSIM" static --vehicle in/v_triangle.yaml
mk in/v_wheel.yaml $V -e '0,/inertia_kgm2: \[0.800, 1.000, 0.800\]/s//inertia_kgm2: [0.800, 1.000, 0.900]/'
E id=V29 what="wheel not axisymmetric (Ixx != Izz)" file=in/v_wheel.yaml: place=front.wheel.inertia_kgm2 value=- \
  -- "$MBSIM" static --vehicle in/v_wheel.yaml
E id=V30 what="a sensors file given as the vehicle" file=$S: place="format: wrong file format" value="got ridesense-sensors" \
  -- "$MBSIM" static --vehicle $S
mk in/v_version.yaml $V -e 's/^version: 1/version: 2/'
E id=V31 what="version 2" file=in/v_version.yaml: place="version: unsupported version" value="got 2" \
  -- "$MBSIM" static --vehicle in/v_version.yaml
mk in/v_version_real.yaml $V -e 's/^version: 1/version: 1.0/'
E id=V32 what="version 1.0 (not an integer)" file=in/v_version_real.yaml: place="version: not an integer" value="got 1.0" \
  -- "$MBSIM" static --vehicle in/v_version_real.yaml
mk in/v_wrong_side.yaml $V -e '0,/wheel_centre:      \[-1233, -760, -120\]/s//wheel_centre:      [-1233, 760, -120]/'
E id=V33 what="left-corner point on the right side" file=in/v_wrong_side.yaml: place=front.hardpoints_mm.wheel_centre value="got [-1233, 760, -120]" \
  -- "$MBSIM" static --vehicle in/v_wrong_side.yaml
mk in/v_coincident.yaml $V -e '0,/lca_rear:          \[-1033, -450, -265\]/s//lca_rear:          [-1433, -400, -270]/'
E id=V34 what="lower-arm inner pivots coincide" file=in/v_coincident.yaml: place=front.hardpoints_mm.lca_rear value="got [-1433, -400, -270]" \
  -- "$MBSIM" static --vehicle in/v_coincident.yaml
mk in/v_rear_ahead.yaml $V -e 's/wheel_centre:      \[1327, -797, -100\]/wheel_centre:      [-2327, -797, -100]/'
E id=V35 what="rear axle ahead of the front axle" file=in/v_rear_ahead.yaml: place=rear.hardpoints_mm.wheel_centre value="got ISO 8855 x" \
  -- "$MBSIM" static --vehicle in/v_rear_ahead.yaml
mk in/v_singular.yaml $V -e 's/tierod_inner:      \[-1033, -400, -120\]/tierod_inner:      [-1213, -712.5, -107.5]/'
E id=V36 what="singular corner: tie-rod inner point on the steering axis" file=in/v_singular.yaml: place=front.hardpoints_mm value="got condition number" out=out/V36 \
  -- "$BIN/fitmodel" fit --vehicle in/v_singular.yaml --out out/V36/m.yaml --samples out/V36/s.csv
mk in/v_no_equilibrium.yaml $V -e 's/stiffness_npm: 50000/stiffness_npm: 100/g'
E id=V37 what="cannot assemble: springs of 100 N/m, no equilibrium within the travel" file=in/v_no_equilibrium.yaml: place="(vehicle)" value="got force residual" out=out/V37 \
  -- "$MBSIM" generate --vehicle in/v_no_equilibrium.yaml --sensors $S --scenarios $SCN --out out/V37 --quiet
E id=V38 what="missing file" file=in/no_such_vehicle.yaml: place="(document): cannot read the file" value="got no such file" \
  -- "$MBSIM" static --vehicle in/no_such_vehicle.yaml
E id=V39 what="a folder" file=empty_folder: place="(document): cannot read the file" value="got a directory" \
  -- "$MBSIM" static --vehicle empty_folder
printf '\xff\xfe\x00bad' >in/v_binary.yaml
E id=V40 what="binary garbage" file=in/v_binary.yaml: place="(document)" value=- \
  -- "$MBSIM" static --vehicle in/v_binary.yaml
# tangential tyre forces (tyre.horizontal; docs/configs.md)
mk in/v_horizontal_model.yaml $V -e '0,/unloaded_radius_m: 0.3}/s//unloaded_radius_m: 0.3, horizontal: pacejka}/'
E id=V41 what="tyre.horizontal not a model name" file=in/v_horizontal_model.yaml: place="front.tyre.horizontal: not an allowed value" value="got pacejka" \
  -- "$MBSIM" static --vehicle in/v_horizontal_model.yaml
mk in/v_horizontal_unused.yaml $V -e '0,/unloaded_radius_m: 0.3}/s//unloaded_radius_m: 0.3, reference_load_n: 4000}/'
E id=V42 what="a tangential tyre parameter without horizontal: slip_relaxation" file=in/v_horizontal_unused.yaml: place="front.tyre.reference_load_n: not used by horizontal: none" value="got 4000" \
  -- "$MBSIM" static --vehicle in/v_horizontal_unused.yaml
mk in/v_horizontal_missing.yaml $VT -e '0,/^    slip_stiffness_n: 90000$/{/^    slip_stiffness_n: 90000$/d}'
E id=V43 what="slip_relaxation with slip_stiffness_n missing" file=in/v_horizontal_missing.yaml: place="front.tyre.slip_stiffness_n: missing required key" value="got nothing" \
  -- "$MBSIM" static --vehicle in/v_horizontal_missing.yaml
mk in/v_horizontal_load.yaml $VT -e '0,/reference_load_n: 4000/s//reference_load_n: 0/'
E id=V44 what="zero reference load" file=in/v_horizontal_load.yaml: place="front.tyre.reference_load_n: must be > 0" value="got 0" \
  -- "$MBSIM" static --vehicle in/v_horizontal_load.yaml
mk in/v_horizontal_cornering.yaml $VT -e '0,/cornering_stiffness_nprad: 70000/s//cornering_stiffness_nprad: -70000/'
E id=V45 what="negative cornering stiffness" file=in/v_horizontal_cornering.yaml: place="front.tyre.cornering_stiffness_nprad: must be > 0" value="got -70000" out=out/V45 \
  -- "$MBSIM" generate --vehicle in/v_horizontal_cornering.yaml --sensors $S --scenarios $SCN --out out/V45 --quiet
mk in/v_horizontal_slip.yaml $VT -e '0,/slip_stiffness_n: 90000/s//slip_stiffness_n: stiff/'
E id=V46 what="a word for the slip stiffness" file=in/v_horizontal_slip.yaml: place="front.tyre.slip_stiffness_n: not a number" value="got stiff" \
  -- "$MBSIM" static --vehicle in/v_horizontal_slip.yaml
mk in/v_horizontal_sigma.yaml $VT -e '0,/lateral_relaxation_length_m: 0.49/s//lateral_relaxation_length_m: 0/'
E id=V47 what="zero lateral relaxation length" file=in/v_horizontal_sigma.yaml: place="front.tyre.lateral_relaxation_length_m: must be > 0" value="got 0" out=out/V47 \
  -- "$BIN/fitmodel" fit --vehicle in/v_horizontal_sigma.yaml --out out/V47/m.yaml --samples ''
mk in/v_horizontal_sigma_nan.yaml $VT -e '0,/longitudinal_relaxation_length_m: 0.48/s//longitudinal_relaxation_length_m: .nan/'
E id=V48 what=".nan longitudinal relaxation length" file=in/v_horizontal_sigma_nan.yaml: place="front.tyre.longitudinal_relaxation_length_m: not finite" value="got .nan" \
  -- "$MBSIM" static --vehicle in/v_horizontal_sigma_nan.yaml
mk in/v_horizontal_ratio.yaml $VT -e '0,/rolling_radius_deflection_ratio: 0.333/s//rolling_radius_deflection_ratio: 1.5/'
E id=V49 what="rolling-radius ratio above 1" file=in/v_horizontal_ratio.yaml: place="front.tyre.rolling_radius_deflection_ratio: must be in [0, 1]" value="got 1.5" \
  -- "$MBSIM" static --vehicle in/v_horizontal_ratio.yaml
mk in/v_horizontal_ratio_negative.yaml $VT -e '0,/rolling_radius_deflection_ratio: 0.333/s//rolling_radius_deflection_ratio: -0.1/'
E id=V50 what="negative rolling-radius ratio" file=in/v_horizontal_ratio_negative.yaml: place="front.tyre.rolling_radius_deflection_ratio: must be in [0, 1]" value="got -0.1" \
  -- "$MBSIM" static --vehicle in/v_horizontal_ratio_negative.yaml
mk in/v_horizontal_typo.yaml $VT -e '0,/cornering_stiffness_nprad: 70000/s//cornering_stiffness_npr: 70000/'
E id=V51 what="unknown tangential tyre key (typo)" file=in/v_horizontal_typo.yaml: place="front.tyre.cornering_stiffness_npr: unknown key" value="got cornering_stiffness_npr" \
  -- "$MBSIM" static --vehicle in/v_horizontal_typo.yaml

# --- 2. sensors file (ridesense-sensors) --------------------------------------------------------
GEN=("$MBSIM" generate --vehicle $V --scenarios $SCN --quiet)
E id=S01 what="a vehicle file given as the sensors" file=$V: place="format: wrong file format" value="got ridesense-vehicle" out=out/S01 \
  -- "$BIN/tuneq" --model $M --sensors $V --data ref --out out/S01/t.yaml
mk in/s_rate.yaml $S -e 's/^sample_rate_hz: [0-9]*/sample_rate_hz: 300/'
E id=S02 what="sample rate that does not divide 1000 Hz" file=in/s_rate.yaml: place=sample_rate_hz value="got 300" out=out/S02 \
  -- "${GEN[@]}" --sensors in/s_rate.yaml --out out/S02
mk in/s_rate0.yaml $S -e 's/^sample_rate_hz: [0-9]*/sample_rate_hz: 0/'
E id=S03 what="sample rate 0" file=in/s_rate0.yaml: place="sample_rate_hz: must be > 0" value="got 0" out=out/S03 \
  -- "${GEN[@]}" --sensors in/s_rate0.yaml --out out/S03
mk in/s_seed_negative.yaml $S -e 's/^master_seed: [0-9]*/master_seed: -1/'
E id=S04 what="negative seed" file=in/s_seed_negative.yaml: place=master_seed value="got -1" out=out/S04 \
  -- "${GEN[@]}" --sensors in/s_seed_negative.yaml --out out/S04
mk in/s_seed_big.yaml $S -e 's/^master_seed: [0-9]*/master_seed: 18446744073709551616/'
E id=S05 what="seed 2^64 (out of range)" file=in/s_seed_big.yaml: place="master_seed: out of range" value="got 18446744073709551616" out=out/S05 \
  -- "${GEN[@]}" --sensors in/s_seed_big.yaml --out out/S05
mk in/s_seed_yes.yaml $S -e 's/^master_seed: [0-9]*/master_seed: yes/'
E id=S06 what="'yes' for the seed" file=in/s_seed_yes.yaml: place="master_seed: not an integer" value="got yes" out=out/S06 \
  -- "${GEN[@]}" --sensors in/s_seed_yes.yaml --out out/S06
mk in/s_seed_real.yaml $S -e 's/^master_seed: [0-9]*/master_seed: 1.5/'
E id=S07 what="seed 1.5" file=in/s_seed_real.yaml: place="master_seed: not an integer" value="got 1.5" out=out/S07 \
  -- "${GEN[@]}" --sensors in/s_seed_real.yaml --out out/S07
mk in/s_negative_sigma.yaml $S -e 's/noise_std_radps: [0-9.]*/noise_std_radps: -0.011/'
E id=S08 what="negative noise sigma" file=in/s_negative_sigma.yaml: place="gyroscope.noise_std_radps: must be >= 0" value="got -0.011" out=out/S08 \
  -- "${GEN[@]}" --sensors in/s_negative_sigma.yaml --out out/S08
mk in/s_nan_sigma.yaml $S -e 's/noise_std_m: 0.01/noise_std_m: .nan/'
E id=S09 what=".nan noise sigma" file=in/s_nan_sigma.yaml: place="deflection.noise_std_m: not finite" value="got .nan" out=out/S09 \
  -- "${GEN[@]}" --sensors in/s_nan_sigma.yaml --out out/S09
# shellcheck disable=SC2016  # sed's $ (the last line), not a shell expansion
mk in/s_unknown.yaml $S -e '$a extra: 1'
E id=S10 what="unknown key" file=in/s_unknown.yaml: place="extra: unknown key" value="got extra" out=out/S10 \
  -- "${GEN[@]}" --sensors in/s_unknown.yaml --out out/S10
E id=S11 what="missing file" file=in/no_such_sensors.yaml: place="(document): cannot read the file" value="got no such file" out=out/S11 \
  -- "${GEN[@]}" --sensors in/no_such_sensors.yaml --out out/S11

# --- 3. scenario file (ridesense-scenarios) -----------------------------------------------------
# scn <name> <lines...>: in/c_<name>.yaml with the header and the given lines.
scn() {
  local name=$1
  shift
  printf '%s\n' "format: ridesense-scenarios" "version: 1" "$@" >"in/c_$name.yaml"
}
GEN=("$MBSIM" generate --vehicle $V --sensors $S --quiet)
FLAT="{shape: flat, speed_mps: 5.0, duration_s: 2.0}"
scn empty_runs "runs: []"
E id=C01 what="empty run list" file=in/c_empty_runs.yaml:3: place="runs: no runs" value="got a sequence of 0 items" out=out/C01 \
  -- "${GEN[@]}" --scenarios in/c_empty_runs.yaml --out out/C01
scn no_runs "defaults: {duration_s: 1.0}"
E id=C02 what="no matrix and no runs" file=in/c_no_runs.yaml: place="(document): no runs" value="got no matrix and no runs" out=out/C02 \
  -- "${GEN[@]}" --scenarios in/c_no_runs.yaml --out out/C02
scn runs_map "runs: {a: 1}"
E id=C03 what="runs is a map" file=in/c_runs_map.yaml: place="runs: not a sequence" value="got a map" out=out/C03 \
  -- "${GEN[@]}" --scenarios in/c_runs_map.yaml --out out/C03
scn speed0 "runs:" "  - {shape: flat, speed_mps: 0}"
E id=C04 what="zero speed" file=in/c_speed0.yaml: place="runs[0].speed_mps: must be > 0" value="got 0" out=out/C04 \
  -- "${GEN[@]}" --scenarios in/c_speed0.yaml --out out/C04
scn speed_negative "runs:" "  - {shape: flat, speed_mps: -5.0}"
E id=C05 what="negative speed" file=in/c_speed_negative.yaml: place="runs[0].speed_mps: must be > 0" value="got -5.0" out=out/C05 \
  -- "${GEN[@]}" --scenarios in/c_speed_negative.yaml --out out/C05
scn duration0 "runs:" "  - {shape: flat, speed_mps: 5.0, duration_s: 0}"
E id=C06 what="zero duration" file=in/c_duration0.yaml: place="runs[0].duration_s: must be > 0" value="got 0" out=out/C06 \
  -- "${GEN[@]}" --scenarios in/c_duration0.yaml --out out/C06
scn duration_inf "runs:" "  - {shape: flat, speed_mps: 5.0, duration_s: .inf}"
E id=C07 what="infinite duration" file=in/c_duration_inf.yaml: place="runs[0].duration_s: not finite" value="got .inf" out=out/C07 \
  -- "${GEN[@]}" --scenarios in/c_duration_inf.yaml --out out/C07
scn defaults_duration "defaults: {duration_s: 0}" "runs:" "  - {shape: flat, speed_mps: 5.0}"
E id=C08 what="zero default duration" file=in/c_defaults_duration.yaml: place="defaults.duration_s: must be > 0" value="got 0" out=out/C08 \
  -- "${GEN[@]}" --scenarios in/c_defaults_duration.yaml --out out/C08
scn obstacle_late "runs:" "  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 0.50, side: left, obstacle_time_s: 2.0, duration_s: 1.0}"
E id=C09 what="obstacle after the end of the run" file=in/c_obstacle_late.yaml: place=runs[0].obstacle_time_s value="got obstacle_time_s 2" out=out/C09 \
  -- "${GEN[@]}" --scenarios in/c_obstacle_late.yaml --out out/C09
scn rear_on_obstacle "runs:" "  - {shape: bump, speed_mps: 1.0, height_m: 0.05, length_m: 0.50, side: left, obstacle_time_s: 0.3, duration_s: 1.0}"
E id=C10 what="run ends before the rear axle leaves the obstacle" file=in/c_rear_on_obstacle.yaml: place=runs[0].duration_s value="got duration_s 1" out=out/C10 \
  -- "${GEN[@]}" --scenarios in/c_rear_on_obstacle.yaml --out out/C10
scn flat_height "runs:" "  - {shape: flat, speed_mps: 5.0, height_m: 0.05}"
E id=C11 what="flat run with a height" file=in/c_flat_height.yaml: place="runs[0].height_m: not used by a flat run" value="got 0.05" out=out/C11 \
  -- "${GEN[@]}" --scenarios in/c_flat_height.yaml --out out/C11
scn no_side "runs:" "  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 0.50}"
E id=C12 what="bump without side" file=in/c_no_side.yaml: place="runs[0].side: missing required key" value="got nothing" out=out/C12 \
  -- "${GEN[@]}" --scenarios in/c_no_side.yaml --out out/C12
scn side_yes "runs:" "  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 0.50, side: yes}"
E id=C13 what="'yes' for the side" file=in/c_side_yes.yaml: place="runs[0].side: not an allowed value" value="got yes" out=out/C13 \
  -- "${GEN[@]}" --scenarios in/c_side_yes.yaml --out out/C13
scn shape "runs:" "  - {shape: ramp, speed_mps: 10.0}"
E id=C14 what="unknown shape" file=in/c_shape.yaml: place="runs[0].shape: not an allowed value" value="got ramp" out=out/C14 \
  -- "${GEN[@]}" --scenarios in/c_shape.yaml --out out/C14
scn bad_id "runs:" "  - {id: 'a/b', shape: flat, speed_mps: 5.0, duration_s: 2.0}"
E id=C15 what="id with a '/'" file=in/c_bad_id.yaml: place="runs[0].id: invalid scenario id" value="got a/b" out=out/C15 \
  -- "${GEN[@]}" --scenarios in/c_bad_id.yaml --out out/C15
scn id_on "runs:" "  - {id: on, shape: flat, speed_mps: 5.0, duration_s: 2.0}"
E id=C16 what="YAML 1.1 boolean 'on' as the id (a string)" file=in/c_id_on.yaml: place=runs[0].id value="got on" out=out/C16 \
  -- "${GEN[@]}" --scenarios in/c_id_on.yaml --out out/C16
scn id_null "runs:" "  - {id: ~, shape: flat, speed_mps: 5.0, duration_s: 2.0}"
E id=C17 what="null id" file=in/c_id_null.yaml: place="runs[0].id: not a string" value="got null" out=out/C17 \
  -- "${GEN[@]}" --scenarios in/c_id_null.yaml --out out/C17
scn duplicate_ids "runs:" "  - $FLAT" "  - $FLAT"
E id=C18 what="two runs with the same generated id" file=in/c_duplicate_ids.yaml:5: place="runs[1]: duplicate scenario id" value="got flat_v5.0" out=out/C18 \
  -- "${GEN[@]}" --scenarios in/c_duplicate_ids.yaml --out out/C18
scn duplicate_key "runs:" "  - {shape: flat, shape: bump, speed_mps: 5.0, duration_s: 2.0}"
E id=C19 what="duplicate key in a flow map" file=in/c_duplicate_key.yaml: place="runs[0].shape: duplicate key" value=- out=out/C19 \
  -- "${GEN[@]}" --scenarios in/c_duplicate_key.yaml --out out/C19
scn max_steps "simulation: {max_steps: 1.5}" "runs:" "  - $FLAT"
E id=C20 what="max_steps 1.5" file=in/c_max_steps.yaml: place="simulation.max_steps: not an integer" value="got 1.5" out=out/C20 \
  -- "${GEN[@]}" --scenarios in/c_max_steps.yaml --out out/C20
scn rtol "simulation: {relative_tolerance: 1}" "runs:" "  - $FLAT"
E id=C21 what="relative tolerance 1" file=in/c_rtol.yaml: place=simulation.relative_tolerance value="got 1" out=out/C21 \
  -- "${GEN[@]}" --scenarios in/c_rtol.yaml --out out/C21
scn output_step "simulation: {output_step_s: 0}" "runs:" "  - $FLAT"
E id=C22 what="output step 0" file=in/c_output_step.yaml: place=simulation.output_step_s value="got 0" out=out/C22 \
  -- "${GEN[@]}" --scenarios in/c_output_step.yaml --out out/C22
scn solver "simulation: {nonlinear_solver: newton}" "runs:" "  - $FLAT"
E id=C23 what="unknown nonlinear solver" file=in/c_solver.yaml: place="simulation.nonlinear_solver: not an allowed value" value="got newton" out=out/C23 \
  -- "${GEN[@]}" --scenarios in/c_solver.yaml --out out/C23
scn matrix_empty "matrix: {shape: [], speed_mps: [5.0], height_m: [0.05], length_m: [0.5], side: [both]}"
E id=C24 what="empty matrix list" file=in/c_matrix_empty.yaml: place="matrix.shape: empty sequence" value="got a sequence of 0 items" out=out/C24 \
  -- "${GEN[@]}" --scenarios in/c_matrix_empty.yaml --out out/C24
scn matrix_speed "matrix: {shape: [bump], speed_mps: [7.55], height_m: [0.05], length_m: [0.5], side: [both]}"
E id=C25 what="matrix speed finer than the id shows" file=in/c_matrix_speed.yaml: place=matrix.speed_mps value="got 7.55" out=out/C25 \
  -- "${GEN[@]}" --scenarios in/c_matrix_speed.yaml --out out/C25
scn height_negative "runs:" "  - {shape: pothole, speed_mps: 10.0, height_m: -0.05, length_m: 0.50, side: both}"
E id=C26 what="negative obstacle height" file=in/c_height_negative.yaml: place="runs[0].height_m: must be > 0" value="got -0.05" out=out/C26 \
  -- "${GEN[@]}" --scenarios in/c_height_negative.yaml --out out/C26
scn unclosed "runs:" "  - {shape: flat, speed_mps: 5.0, duration_s: 2.0"
E id=C27 what="malformed YAML (unclosed '{')" file=in/c_unclosed.yaml: place="(document): invalid YAML" value=- out=out/C27 \
  -- "${GEN[@]}" --scenarios in/c_unclosed.yaml --out out/C27
E id=C28 what="a vehicle file given as the scenarios" file=$V: place="format: wrong file format" value="got ridesense-vehicle" out=out/C28 \
  -- "${GEN[@]}" --scenarios $V --out out/C28
# Roads (docs/roads.md): random roads, events, measured profiles (CSV next to the scenario file).
ISO="type: iso8608, seed: 1"
scn road_class "runs:" "  - {speed_mps: 10.0, duration_s: 2.0, road: {$ISO, class: Z}}"
E id=C29 what="unknown ISO 8608 class" file=in/c_road_class.yaml: place="runs[0].road.class: not an allowed value" value="got Z" out=out/C29 \
  -- "${GEN[@]}" --scenarios in/c_road_class.yaml --out out/C29
scn road_band_empty "runs:" "  - {speed_mps: 10.0, duration_s: 2.0, road: {$ISO, class: C, band_cycles_per_m: [0.1, 0.1]}}"
E id=C30 what="empty ISO 8608 band" file=in/c_road_band_empty.yaml: place="runs[0].road.band_cycles_per_m: the band is empty" value="got [0.1, 0.1]" out=out/C30 \
  -- "${GEN[@]}" --scenarios in/c_road_band_empty.yaml --out out/C30
scn road_band_inverted "runs:" "  - {speed_mps: 10.0, duration_s: 2.0, road: {$ISO, class: C, band_cycles_per_m: [2.83, 0.011]}}"
E id=C31 what="inverted ISO 8608 band" file=in/c_road_band_inverted.yaml: place="runs[0].road.band_cycles_per_m: the band is inverted" value="got [2.83, 0.011]" out=out/C31 \
  -- "${GEN[@]}" --scenarios in/c_road_band_inverted.yaml --out out/C31
scn road_both_levels "runs:" "  - {speed_mps: 10.0, duration_s: 2.0, road: {$ISO, class: C, gd_n0_m3: 2.0e-4}}"
E id=C32 what="a class and a Gd(n0)" file=in/c_road_both_levels.yaml: place="runs[0].road.gd_n0_m3: both a class and a Gd(n0)" value="got 2.0e-4" out=out/C32 \
  -- "${GEN[@]}" --scenarios in/c_road_both_levels.yaml --out out/C32
scn road_coarse "runs:" "  - {speed_mps: 10.0, duration_s: 2.0, road: {$ISO, class: C, sample_spacing_m: 0.5}}"
E id=C33 what="road samples too coarse for the band" file=in/c_road_coarse.yaml: place="runs[0].road.sample_spacing_m: too coarse for the band" value="got 0.5" out=out/C33 \
  -- "${GEN[@]}" --scenarios in/c_road_coarse.yaml --out out/C33
scn road_and_shape "runs:" "  - {id: r, shape: bump, speed_mps: 10.0, duration_s: 2.0, road: {$ISO, class: C}}"
E id=C34 what="a shape and a road" file=in/c_road_and_shape.yaml: place="runs[0].shape: not used by a run with a road" value="got bump" out=out/C34 \
  -- "${GEN[@]}" --scenarios in/c_road_and_shape.yaml --out out/C34
scn road_no_id "runs:" "  - {speed_mps: 10.0, duration_s: 2.0, road: {type: events, events: [{type: step, at_m: 1.0, side: both, height_m: 0.02, length_m: 0.05}]}}"
E id=C35 what="an events road without an id" file=in/c_road_no_id.yaml: place="runs[0].id: a run with a road needs an id" value="got none" out=out/C35 \
  -- "${GEN[@]}" --scenarios in/c_road_no_id.yaml --out out/C35
# profile <name> <rows...>: in/p_<name>.csv with the header line and the given rows, and
# in/c_p_<name>.yaml, one 2 s run at 10 m/s over it (20 m needed).
profile() {
  local name=$1
  shift
  printf '%s\n' "distance [m],left [mm],right [mm]" "$@" >"in/p_$name.csv"
  scn "p_$name" "runs:" "  - {id: p, speed_mps: 10.0, duration_s: 2.0, road: {type: profile, file: p_$name.csv}}"
}
rows() { local i; for ((i = 0; i < $1; i++)); do echo "$i,0.0,0.0"; done; }
mapfile -t LONG < <(rows 30)
profile nonmonotonic "0,0,0" "1,0,0" "1,0,0" "${LONG[@]:3}"
E id=C36 what="profile distance not increasing" file=in/p_nonmonotonic.csv:4: place="distance: the distance does not increase" value="got 1 after 1 m" out=out/C36 \
  -- "${GEN[@]}" --scenarios in/c_p_nonmonotonic.yaml --out out/C36
profile nan "${LONG[@]:0:5}" "5,nan,0" "${LONG[@]:6}"
E id=C37 what="NaN in a profile" file=in/p_nan.csv:7: place="left: not finite" value="got nan" out=out/C37 \
  -- "${GEN[@]}" --scenarios in/c_p_nan.yaml --out out/C37
printf '%s\n' "distance [m],left [in],right [mm]" "${LONG[@]}" >in/p_units.csv
scn p_units "runs:" "  - {id: p, speed_mps: 10.0, duration_s: 2.0, road: {type: profile, file: p_units.csv}}"
E id=C38 what="profile height in inches" file=in/p_units.csv:1: place="left: unknown unit" value="got [in]" out=out/C38 \
  -- "${GEN[@]}" --scenarios in/c_p_units.yaml --out out/C38
profile few "0,0,0" "1,0,0"
E id=C39 what="a profile of two rows" file=in/p_few.csv:3: place="rows: too few rows" value="got 2" out=out/C39 \
  -- "${GEN[@]}" --scenarios in/c_p_few.yaml --out out/C39
profile short "${LONG[@]:0:10}"
E id=C40 what="a profile shorter than the run" file=in/c_p_short.yaml: place="runs[0].road.file: the profile is shorter than the run needs" value="got p_short.csv covers 9 m" out=out/C40 \
  -- "${GEN[@]}" --scenarios in/c_p_short.yaml --out out/C40

# --- 4. reduced model file (ridesense-reduced-model) --------------------------------------------
OL=("$BIN/fitmodel" openloop --vehicle $V --data ref --paper $P --jobs 1)
TQ=("$BIN/tuneq" --sensors $S --data ref --calibration-every 1 --no-optimise --jobs 1)
EK=("$BIN/ekf-run" ref --paper $P --jobs 1 --quiet)
OB=("$BIN/observability" --data ref --paper $P --stride-ms 200 --jobs 1)
head -c 3000 $M >in/m_truncated.yaml
E id=M01 what="truncated model (head -c 3000)" file=in/m_truncated.yaml: place="(document): invalid YAML" value=- out=out/M01 \
  -- "${EK[@]}" --model in/m_truncated.yaml --tuning $T --out out/M01
E id=M02 what="a tuning file given as the model" file=$T: place="format: wrong file format" value="got ridesense-tuning" out=out/M02 \
  -- "${TQ[@]}" --model $T --out out/M02/t.yaml
mk in/m_nan.yaml $M -e '0,/strut_length_static_m: [0-9.e-]*/s//strut_length_static_m: .nan/'
E id=M03 what=".nan coefficient" file=in/m_nan.yaml: place="corners.FL.strut_length_static_m: not finite" value="got .nan" out=out/M03 \
  -- "${OB[@]}" --model in/m_nan.yaml --out out/M03
mk in/m_stiffness.yaml $M -e '0,/spring: {stiffness_npm: [0-9.e]*/s//spring: {stiffness_npm: 0/'
E id=M04 what="zero spring stiffness" file=in/m_stiffness.yaml: place="corners.FL.spring.stiffness_npm: must be > 0" value="got 0" out=out/M04 \
  -- "${OL[@]}" --model in/m_stiffness.yaml --out out/M04
mk in/m_unknown.yaml $M -e '/^z_static:/a colour: red'
E id=M05 what="unknown key" file=in/m_unknown.yaml: place="colour: unknown key" value="got colour" out=out/M05 \
  -- "${EK[@]}" --model in/m_unknown.yaml --tuning $T --out out/M05
mk in/m_duplicate.yaml $M -e '/^z_static:/p'
E id=M06 what="duplicate key" file=in/m_duplicate.yaml: place="z_static: duplicate key" value="got z_static again" out=out/M06 \
  -- "${TQ[@]}" --model in/m_duplicate.yaml --out out/M06/t.yaml
mk in/m_hash.yaml $M -e 's/vehicle_hash: "[0-9a-f]*"/vehicle_hash: "0123"/'
E id=M07 what="vehicle hash not 16 hex digits" file=in/m_hash.yaml: place="provenance.vehicle_hash: not a config hash" value='got "0123"' out=out/M07 \
  -- "${OB[@]}" --model in/m_hash.yaml --out out/M07
mk in/m_symmetric.yaml $M -e '/^inverse_mass_static:/{n;s/^\(  - \[[^,]*, [^,]*, \)[^,]*,/\1-5.0e-06,/}'
E id=M08 what="inverse mass matrix not symmetric" file=in/m_symmetric.yaml: place="inverse_mass_static[0][2]: not symmetric" value="got -5.0e-06" out=out/M08 \
  -- "${EK[@]}" --model in/m_symmetric.yaml --tuning $T --out out/M08
mk in/m_definite.yaml $M -e '/^inverse_mass_static:/{n;s/^  - \[/  - [-/}'
E id=M09 what="inverse mass matrix not positive definite" file=in/m_definite.yaml: place="inverse_mass_static[0][0]: not positive definite" value="got Cholesky pivot 0" out=out/M09 \
  -- "${TQ[@]}" --model in/m_definite.yaml --out out/M09/t.yaml
mk in/m_yes.yaml $M -e 's/points: \([0-9]*\)}/points: yes}/'
E id=M10 what="'yes' for an integer" file=in/m_yes.yaml: place="provenance.travel_sweep.points: not an integer" value="got yes" out=out/M10 \
  -- "${OL[@]}" --model in/m_yes.yaml --out out/M10
mk in/m_items.yaml $M -e 's/^gravity_force: \[[^,]*, /gravity_force: [/'
E id=M11 what="6 numbers where 7 are expected" file=in/m_items.yaml: place="gravity_force: wrong number of items" value="got a sequence of 6 items" out=out/M11 \
  -- "${OB[@]}" --model in/m_items.yaml --out out/M11
E id=M12 what="missing file" file=in/no_such_model.yaml: place="(document): cannot read the file" value="got no such file" out=out/M12 \
  -- "${EK[@]}" --model in/no_such_model.yaml --tuning $T --out out/M12
E id=M13 what="model fitted to another vehicle text (no --allow-vehicle-mismatch)" file=models/reduced_other.yaml: place="provenance.vehicle_hash: the model was fitted to another vehicle config" value="fitted to cfg/vehicle_other.yaml" out=out/M13 \
  -- "${OL[@]}" --model models/reduced_other.yaml --out out/M13

# --- 5. tuning file (ridesense-tuning) ----------------------------------------------------------
EK=("$BIN/ekf-run" ref --model $M --paper $P --jobs 1 --quiet)
head -c 2500 $T >in/t_truncated.yaml
E id=T01 what="truncated tuning (head -c 2500)" file=in/t_truncated.yaml: place="(document): invalid YAML" value=- out=out/T01 \
  -- "${EK[@]}" --tuning in/t_truncated.yaml --out out/T01
E id=T02 what="a model file given as the tuning" file=$M: place="format: wrong file format" value="got ridesense-reduced-model" out=out/T02 \
  -- "${EK[@]}" --tuning $M --out out/T02
E id=T03 what="tuning made for another model (no --allow-model-mismatch)" file="$T:$(line $T '^model_hash:'):" place="model_hash: the tuning was made for another reduced model" value="got $(sed -n 's/^model_hash: "\(.*\)"/\1/p' $T)" out=out/T03 \
  -- "$BIN/ekf-run" ref --model models/reduced_other.yaml --tuning $T --paper $P --jobs 1 --quiet --out out/T03
mk in/t_hash.yaml $T -e 's/^model_hash: .*/model_hash: "zz"/'
E id=T04 what="model hash not 16 hex digits" file=in/t_hash.yaml: place="model_hash: not a config hash" value='got "zz"' out=out/T04 \
  -- "${EK[@]}" --tuning in/t_hash.yaml --out out/T04
mk in/t_zero_variance.yaml $T -e '0,/row: accel_y, variance: [0-9.e-]*,/s//row: accel_y, variance: 0,/'
E id=T05 what="zero measurement variance" file=in/t_zero_variance.yaml: place="estimators[0].measurement_noise[0].variance: must be > 0" value="got 0" out=out/T05 \
  -- "${EK[@]}" --tuning in/t_zero_variance.yaml --out out/T05
mk in/t_nan_variance.yaml $T -e '0,/row: accel_y, variance: [0-9.e-]*,/s//row: accel_y, variance: .nan,/'
E id=T06 what=".nan measurement variance" file=in/t_nan_variance.yaml: place="estimators[0].measurement_noise[0].variance: not finite" value="got .nan" out=out/T06 \
  -- "${EK[@]}" --tuning in/t_nan_variance.yaml --out out/T06
mk in/t_tuned.yaml $T -e '0,/^      tuned: [0-9.e-]*/s//      tuned: -1.0/'
E id=T07 what="negative tuned sigma^2(zr_dot)" file=in/t_tuned.yaml: place="estimators[0].contact_rate_variance.tuned: must be > 0" value="got -1.0" out=out/T07 \
  -- "${EK[@]}" --tuning in/t_tuned.yaml --out out/T07
mk in/t_states.yaml $T -e '0,/states: \[z_CG_dot, phi_dot/s//states: [phi_dot, z_CG_dot/'
E id=T08 what="state names in the wrong order" file=in/t_states.yaml: place="estimators[0].process_noise.states[0]: wrong state order" value="got phi_dot" out=out/T08 \
  -- "${EK[@]}" --tuning in/t_states.yaml --out out/T08
mk in/t_calibration.yaml $T -e 's/^calibration_runs: .*/calibration_runs: ["a", "a"]/'
E id=T09 what="a calibration run listed twice" file=in/t_calibration.yaml: place="calibration_runs[1]: duplicate calibration run" value="got a again" out=out/T09 \
  -- "${EK[@]}" --tuning in/t_calibration.yaml --out out/T09
mk in/t_pairs.yaml $T -e 's/^process_noise_pairs: [0-9]*/process_noise_pairs: 0/'
E id=T10 what="zero state pairs" file=in/t_pairs.yaml: place="process_noise_pairs: must be >= 1" value="got 0" out=out/T10 \
  -- "${EK[@]}" --tuning in/t_pairs.yaml --out out/T10
mk in/t_unknown.yaml $T -e '/^process_noise_pairs/a extra_key: 1'
E id=T11 what="unknown key" file=in/t_unknown.yaml: place="extra_key: unknown key" value="got extra_key" out=out/T11 \
  -- "${EK[@]}" --tuning in/t_unknown.yaml --out out/T11
head -n $(($(line $T '^  - name: "imu\+deflection"') - 1)) $T >in/t_imu_only.yaml
E id=T12 what="estimator imu+deflection not in the file (cut between the estimators)" file=in/t_imu_only.yaml place=estimators value='imu+deflection' out=out/T12 \
  -- "${EK[@]}" --tuning in/t_imu_only.yaml --estimator imu+deflection --out out/T12
E id=T13 what="missing file" file=in/no_such_tuning.yaml: place="(document): cannot read the file" value="got no such file" out=out/T13 \
  -- "${EK[@]}" --tuning in/no_such_tuning.yaml --out out/T13
mk in/t_variant.yaml $T -e 's/^estimator_variant: .*/estimator_variant: kalman/'
E id=T14 what="unknown estimator variant" file="in/t_variant.yaml:$(line $T '^estimator_variant:'):" place="estimator_variant" value="got kalman" out=out/T14 \
  -- "${EK[@]}" --tuning in/t_variant.yaml --out out/T14
mk in/t_scale.yaml $T -e '0,/^    process_noise:$/s//    process_noise_scale:\n      scale: 0\n      search: []\n    process_noise:/'
E id=T15 what="Q's consistency scale zero (process_noise_scale.scale)" file="in/t_scale.yaml:$(line in/t_scale.yaml '^      scale: 0'):" place="estimators[0].process_noise_scale.scale: must be > 0" value="got 0" out=out/T15 \
  -- "${EK[@]}" --tuning in/t_scale.yaml --out out/T15

# --- 6. paper tables (configs/paper_tables.yaml) ------------------------------------------------
printf 'table10: [1, 2\n' >in/p_malformed.yaml
E id=P01 what="malformed YAML" file=in/p_malformed.yaml: place="(document): invalid YAML" value=- out=out/P01 \
  -- "$BIN/observability" --model $M --data ref --paper in/p_malformed.yaml --stride-ms 200 --out out/P01
mk in/p_duplicate.yaml $P -e '/^table1_hardpoints_mm:/i table2_mass_inertia: {}'
E id=P02 what="duplicate table" file=in/p_duplicate.yaml: place="table2_mass_inertia: duplicate key" value=- out=out/P02 \
  -- "$BIN/evaluate" report --results res --reference ref --paper in/p_duplicate.yaml --out out/P02
mk in/p_nan.yaml $P -e '/^table11_rmse_asymmetric:/,/pitch:/s/pitch: *\[\([^,]*\), [^,]*,/pitch: [\1, .nan,/'
E id=P03 what=".nan in a triple the tool prints (Table 11)" file=in/p_nan.yaml: place="table11_rmse_asymmetric.estimator1.pitch[1]: not a number" value="got .nan" out=out/P03 \
  -- "$BIN/ekf-run" ref --model $M --tuning $T --paper in/p_nan.yaml --jobs 1 --quiet --out out/P03
mk in/p_pair.yaml $P -e '/^table11_rmse_asymmetric:/,/pitch:/s/pitch: *\[\([^,]*\), [^,]*, \([^]]*\)\]/pitch: [\1, \2]/'
E id=P04 what="2 numbers where a triple is expected" file=in/p_pair.yaml: place="table11_rmse_asymmetric.estimator1.pitch: not a triple" value="got a sequence of 2 items" out=out/P04 \
  -- "$BIN/evaluate" report --results res --reference ref --paper in/p_pair.yaml --out out/P04
E id=P05 what="a vehicle file given as the paper tables" file=$V place=format value=ridesense-vehicle out=out/P05 \
  -- "$BIN/ekf-run" ref --model $M --tuning $T --paper $V --jobs 1 --quiet --out out/P05
E id=P06 what="missing file" file=in/no_such_paper.yaml: place="(document): cannot read the file" value="got no such file" out=out/P06 \
  -- "$BIN/fitmodel" openloop --model $M --vehicle $V --data ref --paper in/no_such_paper.yaml --jobs 1 --out out/P06

# --- 7. reference files (HDF5, format ridesense-reference) --------------------------------------
mkdir -p h
# hdir <name> <file to copy> [<name in the folder>]: a folder h/<name> holding one file.
hdir() {
  mkdir -p "h/$1"
  cp "$2" "h/$1/${3:-$(basename "$2")}"
}
hdir r_truncated $REF && head -c 300000 $REF >h/r_truncated/$ID.h5
hdir r_foreign $EST
hdir r_text $REF && echo "not an HDF5 file" >h/r_text/$ID.h5
hdir r_tmp_only $REF $ID.4242.1.h5.tmp
hdir e_truncated $EST && head -c 100000 $EST >h/e_truncated/$ID.h5
hdir e_foreign $REF
hdir o_truncated $OLF && head -c 20000 $OLF >h/o_truncated/$ID.h5
hdir o_foreign $REF
mkdir -p h/r_mixed && cp $REF h/r_mixed/ && head -c 300000 $REF >h/r_mixed/bump_v9.0_h0.05_l0.50_left.h5
if ((HAVE[h5py])); then
  # Broken copies written with h5py: status removed or changed, version changed, a table with a
  # wrong column or row count, a dataset or attribute removed, a NaN sample, a wrong fingerprint.
  "$PY" - "$REF" "$EST" "$OLF" <<'PYTHON' || fail "test setup: crafting HDF5 files with h5py failed"
import os, shutil, sys
import h5py
import numpy as np
ref, est, ol = sys.argv[1:4]

def broken(src, folder, change, name=None):
    os.makedirs(folder, exist_ok=True)
    dst = os.path.join(folder, name or os.path.basename(src))
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        change(f)

def narrow(path, cols):
    def change(f):
        d = f[path]
        data, attrs = d[()], dict(d.attrs)
        del f[path]
        n = f.create_dataset(path, data=data[:, :cols] if cols > 0 else data[:cols])
        for k, v in attrs.items():
            n.attrs[k] = list(v)[:cols] if k in ("columns", "units") and cols > 0 else v
    return change

def no_status(f): del f.attrs["status"]
def writing(f): f.attrs["status"] = "writing"
def version(f): f.attrs["format_version"] = np.int64(7)
def no_id(f): del f.attrs["scenario_id"]
def no_strut(f): del f["truth/strut_length"]
def fingerprint(f): f.attrs["reference_fingerprint"] = "0000000000000000"
def nan(f):
    d = f["truth/z"]
    a = d[()]
    a[10, 0] = np.nan
    d[...] = a

broken(ref, "h/r_no_status", no_status)
broken(ref, "h/r_writing", writing)
broken(ref, "h/r_version", version)
broken(ref, "h/r_columns", narrow("truth/z", 6))
broken(ref, "h/r_rows", narrow("sensors/deflection", -1))
broken(ref, "h/r_no_dataset", no_strut)
broken(ref, "h/r_no_id", no_id)
broken(ref, "h/r_nan", nan)
broken(est, "h/e_no_status", no_status)
broken(est, "h/e_tmp", no_status, os.path.basename(est)[:-3] + ".4242.1.h5.tmp")
broken(est, "h/e_columns", narrow("estimate/state", 29))
broken(est, "h/e_version", version)
broken(est, "h/e_fingerprint", fingerprint)
broken(ol, "h/o_no_status", no_status)
broken(ol, "h/o_columns", narrow("openloop/z", 5))
PYTHON
fi
EK=("$BIN/ekf-run" --model $M --tuning $T --paper $P --jobs 1 --quiet)
TQ=("$BIN/tuneq" --model $M --sensors $S --calibration-every 1 --no-optimise --jobs 1)
OB=("$BIN/observability" --model $M --paper $P --stride-ms 200 --jobs 1)
OL=("$BIN/fitmodel" openloop --model $M --vehicle $V --paper $P --jobs 1)
EVT=("$BIN/evaluate" table res/baseline)
E id=R01 what="truncated (head -c 300000)" file=h/r_truncated/$ID.h5: place="cannot open: truncated, corrupt or unreadable HDF5 file" value="truncated file: eof = 300000" out=out/R01 \
  -- "${TQ[@]}" --data h/r_truncated --out out/R01/t.yaml
E id=R02 what="truncated, given to ekf-run" file=h/r_truncated/$ID.h5: place="cannot open" value="eof = 300000" out=out/R02 \
  -- "${EK[@]}" h/r_truncated --out out/R02
E id=R03 what="foreign: an estimate file in the reference folder" file=h/r_foreign/$ID.h5: place='/: attribute "format"' value='is "ridesense-estimate"' out=out/R03 \
  -- "${OB[@]}" --data h/r_foreign --out out/R03
E id=R04 what="foreign, as --reference of evaluate" file=h/r_foreign/$ID.h5: place='/: attribute "format"' value='is "ridesense-estimate"' \
  -- "${EVT[@]}" --reference h/r_foreign
E id=R05 what="not an HDF5 file" file=h/r_text/$ID.h5: place="not an HDF5 file" value="file signature not found" out=out/R05 \
  -- "${TQ[@]}" --data h/r_text --out out/R05/t.yaml
E id=R06 what="incomplete: only a *.h5.tmp left by a killed writer" file=h/r_tmp_only: place="no reference files (*.h5)" value=- out=out/R06 \
  -- "${EK[@]}" h/r_tmp_only --out out/R06
E id=R07 what="incomplete: status attribute missing (h5py)" needs=h5py file=h/r_no_status/$ID.h5: place='/: attribute "status" missing' value='expected "complete"' out=out/R07 \
  -- "${TQ[@]}" --data h/r_no_status --out out/R07/t.yaml
E id=R08 what="incomplete: status \"writing\" (h5py)" needs=h5py file=h/r_writing/$ID.h5: place='/: attribute "status"' value='is "writing"' out=out/R08 \
  -- "${OB[@]}" --data h/r_writing --out out/R08
E id=R09 what="format_version 7 (h5py)" needs=h5py file=h/r_version/$ID.h5: place='/: attribute "format_version"' value="is 7" \
  -- "${EVT[@]}" --reference h/r_version
E id=R10 what="wrong shape: /truth/z with 6 columns (h5py)" needs=h5py file=h/r_columns/$ID.h5: place=/truth/z: value="shape [1001, 6], expected [1001, 7]" out=out/R10 \
  -- "${TQ[@]}" --data h/r_columns --out out/R10/t.yaml
E id=R11 what="wrong shape: /sensors/deflection one row short (h5py)" needs=h5py file=h/r_rows/$ID.h5: place=/sensors/deflection: value="shape [250, 4], expected [251, 4]" out=out/R11 \
  -- "${OB[@]}" --data h/r_rows --out out/R11
E id=R12 what="a dataset missing (h5py)" needs=h5py file=h/r_no_dataset/$ID.h5: place=/truth/strut_length: value="no such dataset" \
  -- "${EVT[@]}" --reference h/r_no_dataset
E id=R13 what="scenario_id attribute missing (h5py)" needs=h5py file=h/r_no_id/$ID.h5: place='/: attribute "scenario_id" missing' value=- out=out/R13 \
  -- "${TQ[@]}" --data h/r_no_id --out out/R13/t.yaml
E id=R14 what="NaN sample in /truth/z (h5py), observability" needs=h5py rc=2 file=h/r_nan/$ID.h5 place=/truth/z value=nan out=out/R14 \
  -- "${OB[@]}" --data h/r_nan --out out/R14
E id=R15 what="NaN sample in /truth/z (h5py), open loop" needs=h5py file=h/r_nan/$ID.h5 place=/truth/z value=nan out=out/R15 \
  -- "${OL[@]}" --data h/r_nan --out out/R15
E id=R16 what="a truncated file beside a good one, open loop" file=h/r_mixed/bump_v9.0_h0.05_l0.50_left.h5: place="cannot open" value="eof = 300000" out=out/R16 \
  -- "${OL[@]}" --data h/r_mixed --out out/R16
E id=R17 what="truncated, checked by mbsim summary (report on stdout, exit 1)" rc=1 stream=stdout file="h/r_truncated/$ID.h5: cannot open" place=unreadable value="eof = 300000" \
  -- "$MBSIM" summary h/r_truncated
E id=R18 what="empty folder" file=empty_folder: place="no reference files (*.h5)" value=- out=out/R18 \
  -- "${EK[@]}" empty_folder --out out/R18
E id=R19 what="missing folder" file=no_such_folder: place="not a folder" value=- out=out/R19 \
  -- "${OL[@]}" --data no_such_folder --out out/R19
E id=R20 what="a reference of another dataset: the estimate's reference id missing from --reference" file=empty_folder/$ID.h5: place="no such file" value=- \
  -- "${EVT[@]}" --reference empty_folder

# --- 8. estimate files (HDF5, format ridesense-estimate) ----------------------------------------
EVT=("$BIN/evaluate" table --reference ref)
E id=E01 what="truncated (head -c 100000)" file=h/e_truncated/$ID.h5: place="cannot open: truncated" value="eof = 100000" \
  -- "${EVT[@]}" h/e_truncated
E id=E02 what="foreign: a reference file given as an estimate" file=h/e_foreign/$ID.h5: place='/: attribute "format"' value='is "ridesense-reference", expected "ridesense-estimate"' \
  -- "${EVT[@]}" h/e_foreign
E id=E03 what="incomplete: status missing (h5py)" needs=h5py file=h/e_no_status/$ID.h5: place='/: attribute "status" missing' value=- \
  -- "${EVT[@]}" h/e_no_status
E id=E04 what="incomplete *.h5.tmp given by name (h5py, status missing)" needs=h5py file=h/e_tmp/$ID.4242.1.h5.tmp: place='/: attribute "status" missing' value=- \
  -- "${EVT[@]}" h/e_tmp/$ID.4242.1.h5.tmp
E id=E05 what="wrong shape: /estimate/state with 29 columns (h5py)" needs=h5py file=h/e_columns/$ID.h5: place=/estimate/state: value="shape [1001, 29], expected [1001, 30]" \
  -- "${EVT[@]}" h/e_columns
E id=E06 what="format_version 7 (h5py)" needs=h5py file=h/e_version/$ID.h5: place='/: attribute "format_version"' value="is 7, expected 2" \
  -- "${EVT[@]}" h/e_version
E id=E07 what="made from another reference (fingerprint, h5py)" needs=h5py file=h/e_fingerprint/$ID.h5: place=fingerprint value="'0000000000000000'" \
  -- "${EVT[@]}" h/e_fingerprint
mkdir -p res_e08/baseline/imu && cp h/e_truncated/$ID.h5 res_e08/baseline/imu/
E id=E08 what="truncated estimate in a results folder, evaluate report" file=res_e08/baseline/imu/$ID.h5: place="cannot open" value="eof = 100000" out=out/E08 \
  -- "$BIN/evaluate" report --results res_e08 --reference ref --paper $P --out out/E08
E id=E09 what="estimates folder missing" file=no_such_folder: place="no such file or folder" value=- \
  -- "${EVT[@]}" no_such_folder
# Score files (evaluate score, docs/evaluate.md "Score files"): one of another dataset, a malformed
# line; evaluate score on a missing folder, on one without estimates, on a folder of folders.
mkdir -p sc_e10 && cp -r res/baseline/imu sc_e10/ \
  && "$BIN/evaluate" score sc_e10/imu --reference ref --remove-estimates >/dev/null \
  && sed -i 's/^\(run\t[^\t]*\t[^\t]*\t[^\t]*\t[^\t]*\t\)[^\t]*/\10000000000000000/' sc_e10/imu/scores.tsv \
  || fail "setup of E10: evaluate score failed"
E id=E10 what="score file of another reference dataset (its fingerprint)" file=sc_e10/imu/scores.tsv: place="scored against a reference with fingerprint" value="'0000000000000000'" \
  -- "${EVT[@]}" sc_e10/imu
mkdir -p sc_e11/imu && printf 'format\tridesense-scores\nversion\t2\nrun\t%s.h5\t%s\timu\n' $ID $ID >sc_e11/imu/scores.tsv
E id=E11 what="score file: a run line with 4 fields" file=sc_e11/imu/scores.tsv:3: place="4 fields" value="a run line of version 2 has 36" \
  -- "${EVT[@]}" sc_e11/imu
# the consistency fields (version 2: K, m, mean NIS, m_s, mean NIS_s, mean NEES at the line's end)
mkdir -p sc_e15/imu sc_e16/imu && cp -r res/baseline/imu sc_e15/fresh && "$BIN/evaluate" score sc_e15/fresh --reference ref --remove-estimates >/dev/null \
  || fail "setup of E15: evaluate score failed"
awk -F'\t' -v OFS='\t' '$1 == "run" { $(NF-5) = "many" } 1' sc_e15/fresh/scores.tsv > sc_e15/imu/scores.tsv
awk -F'\t' -v OFS='\t' '$1 == "run" { $(NF-2) = "99" } 1' sc_e15/fresh/scores.tsv > sc_e16/imu/scores.tsv
rm -r sc_e15/fresh
E id=E15 what="score file: the consistency field K not a positive integer" file=sc_e15/imu/scores.tsv:5: place="updates K" value="'many' is not a positive integer" \
  -- "${EVT[@]}" sc_e15/imu
E id=E16 what="score file: more sensor rows m_s than measurement rows m" file=sc_e16/imu/scores.tsv:5: place="sensor rows m_s = 99" value="expected 1 to 13" \
  -- "${EVT[@]}" sc_e16/imu
E id=E12 what="evaluate score: folder missing" file=no_such_folder: place="no such folder" value=- \
  -- "$BIN/evaluate" score no_such_folder --reference ref
mkdir -p sc_e13
E id=E13 what="evaluate score: a folder without estimate files or estimator folders" file=sc_e13: place="no estimate files (*.h5) and no estimator folders" value=- \
  -- "$BIN/evaluate" score sc_e13 --reference ref
E id=E14 what="evaluate score: a folder of folders of estimator folders (results/perturbation)" file=res/baseline place="holds folders" value=- \
  -- "$BIN/evaluate" score res --reference ref
# evaluate score's --keep (estimate files that stay with --remove-estimates) and --comfort-vehicle
# (the comfort metrics too; its vehicle file must have seats); a malformed comfort line (version 3).
mkdir -p sc_e17 && cp -r res/baseline/imu sc_e17/
E id=E17 what="evaluate score --keep without --remove-estimates" file=- place="--keep: only with --remove-estimates" value=- \
  -- "$BIN/evaluate" score sc_e17/imu --reference ref --keep $ID
E id=E18 what="evaluate score --keep of a run the folder does not have" file=sc_e17/imu place="--keep: no_such_run: no estimate file no_such_run.h5 in" value=- \
  -- "$BIN/evaluate" score sc_e17/imu --reference ref --remove-estimates --keep no_such_run
sed '/^seats:/,$d' $V > sc_no_seats.yaml
E id=E19 what="evaluate score --comfort-vehicle: a vehicle file without seats" file=sc_no_seats.yaml: place="the vehicle file has no seats" value=- \
  -- "$BIN/evaluate" score sc_e17/imu --reference ref --comfort-vehicle sc_no_seats.yaml --model $M
[[ $(find sc_e17 -name '*.h5' | wc -l) -gt 0 && ! -e sc_e17/imu/scores.tsv ]] || fail "E17-E19 wrote a score file or removed estimates"
mkdir -p sc_e20/imu && cp -r res/baseline/imu sc_e20/fresh && "$BIN/evaluate" score sc_e20/fresh --reference ref --remove-estimates >/dev/null \
  || fail "setup of E20: evaluate score failed"
{ cat sc_e20/fresh/scores.tsv; printf 'comfort-settings\t0123456789abcdef\ncomfort\t%s.h5\timu\t1\tdriver\t1\t2\n' $ID; } > sc_e20/imu/scores.tsv
rm -r sc_e20/fresh
E id=E20 what="score file: a comfort line of 7 fields (one seat needs 17)" file=sc_e20/imu/scores.tsv:7: place="7 fields" value="a comfort line of 1 seats has 17" \
  -- "${EVT[@]}" sc_e20/imu

# --- 9. open-loop files (HDF5, format ridesense-openloop) and other results read by evaluate ---
EVR=("$BIN/evaluate" report --reference ref --paper $P)
res_with() {  # res_with <dir> <file> <sub-folder>: a results folder with one file in <sub-folder>
  mkdir -p "$1/$3"
  cp "$2" "$1/$3/"
}
res_with res_o01 h/o_truncated/$ID.h5 openloop
E id=O01 what="truncated open-loop file" file=res_o01/openloop/$ID.h5: place="cannot open: truncated" value="eof = 20000" out=out/O01 \
  -- "${EVR[@]}" --results res_o01 --out out/O01
res_with res_o02 h/o_foreign/$ID.h5 openloop
E id=O02 what="foreign: a reference file in results/openloop" file=res_o02/openloop/$ID.h5: place='/: attribute "format"' value='is "ridesense-reference", expected "ridesense-openloop"' out=out/O02 \
  -- "${EVR[@]}" --results res_o02 --out out/O02
if ((HAVE[h5py])); then res_with res_o03 h/o_no_status/$ID.h5 openloop; res_with res_o04 h/o_columns/$ID.h5 openloop; fi
E id=O03 what="incomplete open-loop file (status missing, h5py)" needs=h5py file=res_o03/openloop/$ID.h5: place='/: attribute "status" missing' value=- out=out/O03 \
  -- "${EVR[@]}" --results res_o03 --out out/O03
E id=O04 what="wrong shape: /openloop/z with 5 columns (h5py)" needs=h5py file=res_o04/openloop/$ID.h5: place=/openloop/z: value="shape [1001, 5], expected [1001, 7]" out=out/O04 \
  -- "${EVR[@]}" --results res_o04 --out out/O04
mkdir -p res_o05/observability && echo "garbage,1" >res_o05/observability/ranks.csv
E id=O05 what="results/observability/ranks.csv without its header" file=res_o05/observability/ranks.csv: place="no column 'set'" value=- out=out/O05 \
  -- "${EVR[@]}" --results res_o05 --out out/O05
E id=O06 what="--timing file missing" file=no_such_timing.txt: place="cannot read the timing file" value=- out=out/O06 \
  -- "${EVR[@]}" --results res --timing no_such_timing.txt --out out/O06
printf 'generate abc\n' >in/timing_bad.txt
E id=O07 what="--timing line not '<stage> <seconds>'" file=in/timing_bad.txt:1: place="expected '<stage> <seconds>'" value="got 'generate abc'" out=out/O07 \
  -- "${EVR[@]}" --results res --timing in/timing_bad.txt --out out/O07
printf 'generate 1.5\ngenerate 2.0\n' >in/timing_twice.txt
E id=O11 what="--timing stage given twice" file=in/timing_twice.txt:2: place="stage 'generate' given twice" value=- out=out/O11 \
  -- "${EVR[@]}" --results res --timing in/timing_twice.txt --out out/O11
printf 'evaluate 1.5\n' >in/timing_own.txt
E id=O12 what="--timing stage named evaluate (the report's own)" file=in/timing_own.txt:1: place="stage 'evaluate' is the report's own" value=- out=out/O12 \
  -- "${EVR[@]}" --results res --timing in/timing_own.txt --out out/O12
E id=O08 what="--results folder missing" file=no_such_folder place=--results value=- out=out/O08 \
  -- "${EVR[@]}" --results no_such_folder --out out/O08
E id=O09 what="--reference folder missing" file=no_such_folder: place="not a folder of reference files" value=- out=out/O09 \
  -- "$BIN/evaluate" report --reference no_such_folder --paper $P --results res --out out/O09
E id=O10 what="--tangential-reference folder missing" file=no_such_folder place=--tangential-reference value=- out=out/O10 \
  -- "${EVR[@]}" --results res --tangential-reference no_such_folder --out out/O10

# --- 10. command-line flags ---------------------------------------------------------------------
GEN=("$MBSIM" generate --vehicle $V --sensors $S --scenarios $SCN --quiet)
E id=F01 what="mbsim generate --jobs 0" file=- place=--jobs value="got 0" out=out/F01 -- "${GEN[@]}" --out out/F01 --jobs 0
E id=F02 what="mbsim generate --jobs many (not a number)" file=- place=--jobs value=many out=out/F02 -- "${GEN[@]}" --out out/F02 --jobs many
E id=F03 what="mbsim generate --only an id not in the file" file=$SCN place=--only value=nope out=out/F03 -- "${GEN[@]}" --out out/F03 --only nope
E id=F04 what="negative noise scale" file=- place=--gyroscope-noise-scale value="got -0.5" out=out/F04 -- "${GEN[@]}" --out out/F04 --gyroscope-noise-scale -0.5
E id=F05 what="NaN noise scale" file=- place=--accelerometer-noise-scale value="got nan" out=out/F05 -- "${GEN[@]}" --out out/F05 --accelerometer-noise-scale nan
E id=F06 what="infinite noise scale" file=- place=--deflection-noise-scale value="got inf" out=out/F06 -- "${GEN[@]}" --out out/F06 --deflection-noise-scale inf
E id=F07 what="unknown flag" file=- place=--bogus value=- out=out/F07 -- "${GEN[@]}" --out out/F07 --bogus
E id=F08 what="no subcommand" file=- place="A subcommand is required" value=- -- "$MBSIM"
E id=F09 what="mbsim static --speed nan" file=- place=--speed value=nan -- "$MBSIM" static --vehicle $V --speed nan
E id=F10 what="mbsim static --speed inf" file=- place=--speed value=inf -- "$MBSIM" static --vehicle $V --speed inf
E id=F11 what="mbsim kinematics --corner XX" file=- place=--corner value="got XX" out=out/F11 -- "$MBSIM" kinematics --vehicle $V --corner XX -o out/F11/k.csv
E id=F12 what="mbsim kinematics --min above --max" file=- place="--min: must be below --max" value="got --min 0.1" out=out/F12 -- "$MBSIM" kinematics --vehicle $V --min 0.1 --max 0 -o out/F12/k.csv
E id=F13 what="mbsim kinematics --points 1" file=- place=--points value="Value 1 not in range 2 to 100000" -- "$MBSIM" kinematics --vehicle $V --points 1
E id=F14 what="mbsim kinematics --max inf" file=- place="travel range" value="inf" out=out/F14 -- "$MBSIM" kinematics --vehicle $V --max inf -o out/F14/k.csv
E id=F15 what="mbsim kinematics beyond the mechanism's travel (a failed sweep: exit 1)" rc=1 file=- place="corner FL" value="did not converge" out=out/F15 -- "$MBSIM" kinematics --vehicle $V --min -5 --max 5 -o out/F15/k.csv
E id=F16 what="mbsim summary of a missing folder" file=no_such_folder place="not a folder" value=- -- "$MBSIM" summary no_such_folder
PER=("$MBSIM" perturb --vehicle $V)
E id=F17 what="mbsim perturb --seed -1" needs=perturb file=- place=--seed value="got -1" out=out/F17 -- "${PER[@]}" --seed -1 --out out/F17/p.yaml
E id=F18 what="mbsim perturb without --out or --out-dir" needs=perturb file=- place="--out FILE" value=- -- "${PER[@]}" --seed 1
E id=F19 what="mbsim perturb --out and --out-dir" needs=perturb file=- place="--out-dir DIR" value=- out=out/F19 -- "${PER[@]}" --seed 1 --out out/F19/p.yaml --out-dir out/F19/d
E id=F20 what="mbsim perturb --sets with --out" needs=perturb file=- place="--sets needs --out-dir" value=- out=out/F20 -- "${PER[@]}" --seed 1 --out out/F20/p.yaml --sets 3
E id=F21 what="mbsim perturb --sets 0" needs=perturb file=- place=--sets value="got 0" out=out/F21 -- "${PER[@]}" --seed 1 --out-dir out/F21 --sets 0
E id=F22 what="mbsim perturb --mass-inertia-range 1" needs=perturb file=- place=--mass-inertia-range value="got 1" out=out/F22 -- "${PER[@]}" --seed 1 --out out/F22/p.yaml --mass-inertia-range 1
E id=F23 what="mbsim perturb --stiffness-damping-range -0.1" needs=perturb file=- place=--stiffness-damping-range value="got -0.1" out=out/F23 -- "${PER[@]}" --seed 1 --out out/F23/p.yaml --stiffness-damping-range -0.1
E id=F24 what="mbsim perturb --hardpoint-sigma nan" needs=perturb file=- place=--hardpoint-sigma value="got nan" out=out/F24 -- "${PER[@]}" --seed 1 --out out/F24/p.yaml --hardpoint-sigma nan
E id=F25 what="mbsim perturb --hardpoint-sigma 0.5: an unusable draw (exit 1)" needs=perturb rc=1 file=out/F25/p.yaml place="seed 1: the perturbed vehicle is unusable, no file written" value=- out=out/F25 -- "${PER[@]}" --seed 1 --out out/F25/p.yaml --hardpoint-sigma 0.5
E id=F26 what="mbsim perturb without --seed" needs=perturb file=- place="--seed is required" value=- out=out/F26 -- "${PER[@]}" --out out/F26/p.yaml
FIT=("$BIN/fitmodel" fit --vehicle $V --samples '')
E id=F27 what="fitmodel fit --travel-points 1" file=- place=--travel-points value="got 1" out=out/F27 -- "${FIT[@]}" --out out/F27/m.yaml --travel-points 1
E id=F28 what="fitmodel fit --travel-min above --travel-max" file=- place=--travel-min value="got 0.1" out=out/F28 -- "${FIT[@]}" --out out/F28/m.yaml --travel-min 0.1 --travel-max -0.1
E id=F29 what="fitmodel fit --constraint-samples 10" file=- place=--constraint-samples value="got 10" out=out/F29 -- "${FIT[@]}" --out out/F29/m.yaml --constraint-samples 10
E id=F30 what="fitmodel fit --constraint-heave 0" file=- place=--constraint-heave value="got 0" out=out/F30 -- "${FIT[@]}" --out out/F30/m.yaml --constraint-heave 0
E id=F31 what="fitmodel fit --seed -1 (wraps to 2^64 - 1)" file=- place=--seed value=-1 out=out/F31 -- "${FIT[@]}" --out out/F31/m.yaml --seed -1
E id=F32 what="fitmodel fit --travel-points 2.5" file=- place=--travel-points value=2.5 out=out/F32 -- "${FIT[@]}" --out out/F32/m.yaml --travel-points 2.5
E id=F33 what="fitmodel fit --travel-max 5: beyond the travel (a failed sweep: exit 1)" rc=1 file=- place="corner FL" value="did not converge" out=out/F33 -- "${FIT[@]}" --out out/F33/m.yaml --travel-max 5
OL=("$BIN/fitmodel" openloop --model $M --vehicle $V --paper $P)
E id=F34 what="fitmodel openloop --jobs 0" file=- place=--jobs value="got 0" out=out/F34 -- "${OL[@]}" --data ref --out out/F34 --jobs 0
E id=F35 what="fitmodel openloop --data: an empty folder" file=empty_folder place="no reference files (*.h5)" value=- out=out/F35 -- "${OL[@]}" --data empty_folder --out out/F35
TQ=("$BIN/tuneq" --model $M --sensors $S --data ref --no-optimise)
E id=F36 what="tuneq --calibration-every 0" file=- place=--calibration-every value="got 0" out=out/F36 -- "${TQ[@]}" --out out/F36/t.yaml --calibration-every 0
E id=F92 what="tuneq --scale-iterations 0" file=- place=--scale-iterations value="got 0" out=out/F92 -- "${TQ[@]}" --out out/F92/t.yaml --scale-iterations 0
E id=F37 what="tuneq --calibration-offset beyond the runs" file=- place=--calibration-offset value=- out=out/F37 -- "${TQ[@]}" --out out/F37/t.yaml --calibration-offset 5
E id=F38 what="tuneq --calibration-runs: an id not in the folder" file=ref/nope.h5 place="no such file" value=- out=out/F38 -- "${TQ[@]}" --out out/F38/t.yaml --calibration-runs nope
E id=F39 what="tuneq --calibration-runs: the same id twice" file=- place=--calibration-runs value=$ID out=out/F39 -- "${TQ[@]}" --out out/F39/t.yaml --calibration-runs $ID $ID
E id=F40 what="tuneq --zcg-variance 0" file=- place=--zcg-variance value="got 0" out=out/F40 -- "${TQ[@]}" --out out/F40/t.yaml --zcg-variance 0
E id=F41 what="tuneq --p0-rate inf" file=- place=--p0-rate value="got inf" out=out/F41 -- "${TQ[@]}" --out out/F41/t.yaml --p0-rate inf
E id=F42 what="tuneq --iterations 0" file=- place=--iterations value="got 0" out=out/F42 -- "$BIN/tuneq" --model $M --sensors $S --data ref --calibration-every 1 --out out/F42/t.yaml --iterations 0
E id=F67 what="tuneq --variant kalman" file=- place=--variant value=kalman out=out/F67 -- "$BIN/tuneq" --model $M --sensors $S --data ref --calibration-every 1 --out out/F67/t.yaml --variant kalman
E id=F43 what="tuneq --decades -1" file=- place=--decades value="got -1" out=out/F43 -- "$BIN/tuneq" --model $M --sensors $S --data ref --calibration-every 1 --out out/F43/t.yaml --decades -1
E id=F44 what="tuneq --jobs 0" file=- place=--jobs value="got 0" out=out/F44 -- "${TQ[@]}" --out out/F44/t.yaml --jobs 0
E id=F45 what="tuneq --data: a missing folder" file=no_such_folder place="no such file or folder" value=- out=out/F45 -- "$BIN/tuneq" --model $M --sensors $S --data no_such_folder --no-optimise --out out/F45/t.yaml
EK=("$BIN/ekf-run" ref --model $M --tuning $T --paper $P --quiet)
E id=F46 what="ekf-run --estimator foo" file=- place=--estimator value=foo out=out/F46 -- "${EK[@]}" --out out/F46 --estimator foo
E id=F47 what="ekf-run --noise-scale -1" file=- place=--noise-scale value="got -1" out=out/F47 -- "${EK[@]}" --out out/F47 --noise-scale -1
E id=F48 what="ekf-run --imu-noise-scale nan" file=- place=--imu-noise-scale value="got nan" out=out/F48 -- "${EK[@]}" --out out/F48 --imu-noise-scale nan
E id=F49 what="ekf-run --contact-rate-variance 0" file=- place=--contact-rate-variance value="got 0" out=out/F49 -- "${EK[@]}" --out out/F49 --contact-rate-variance 0
E id=F50 what="ekf-run --zr-variance -1" file=- place=--zr-variance value="got -1" out=out/F50 -- "${EK[@]}" --out out/F50 --zr-variance -1
E id=F51 what="ekf-run --zcg-variance nan" file=- place=--zcg-variance value="got nan" out=out/F51 -- "${EK[@]}" --out out/F51 --zcg-variance nan
E id=F52 what="ekf-run --jobs 0" file=- place=--jobs value="got 0" out=out/F52 -- "${EK[@]}" --out out/F52 --jobs 0
E id=F53 what="ekf-run: an input that does not exist" file=no_such_file.h5 place="no such file or folder" value=- out=out/F53 -- "$BIN/ekf-run" no_such_file.h5 --model $M --tuning $T --paper $P --quiet --out out/F53
OB=("$BIN/observability" --model $M --data ref --paper $P)
E id=F54 what="observability --stride-ms 0" file=- place=--stride-ms value="got 0" out=out/F54 -- "${OB[@]}" --out out/F54 --stride-ms 0
E id=F55 what="observability --tolerance 2" file=- place=--tolerance value="got 2" out=out/F55 -- "${OB[@]}" --out out/F55 --tolerance 2
E id=F56 what="observability --sensitivity abc" file=- place=--sensitivity value="'abc'" out=out/F56 -- "${OB[@]}" --out out/F56 --sensitivity abc
E id=F57 what="observability --sensitivity with an empty item" file=- place=--sensitivity value="''" out=out/F57 -- "${OB[@]}" --out out/F57 --sensitivity 1e-6,,1e-8
E id=F58 what="observability --sensitivity 1e-6,2" file=- place=--sensitivity value=2 out=out/F58 -- "${OB[@]}" --out out/F58 --sensitivity 1e-6,2
E id=F59 what="observability --scale foo" file=- place=--scale value=foo out=out/F59 -- "${OB[@]}" --out out/F59 --scale foo
E id=F60 what="observability --gravity -9.81" file=- place=--gravity value="got -9.81" out=out/F60 -- "${OB[@]}" --out out/F60 --gravity -9.81
E id=F61 what="observability --jobs 300" file=- place=--jobs value="Value 300 not in range 1 to 256" out=out/F61 -- "${OB[@]}" --out out/F61 --jobs 300
E id=F62 what="observability --data: a missing folder" file=no_such_folder place="not a folder" value=- out=out/F62 -- "$BIN/observability" --model $M --data no_such_folder --paper $P --out out/F62
E id=F63 what="evaluate table --group-by colour" file=- place="unknown group field" value="'colour'" -- "$BIN/evaluate" table res/baseline --reference ref --group-by colour
E id=F64 what="evaluate table without estimates" file=- place="estimates is required" value=- -- "$BIN/evaluate" table --reference ref
E id=F65 what="evaluate table --reference: a missing folder" file=no_such_folder place="not a folder of reference files" value=- -- "$BIN/evaluate" table res/baseline --reference no_such_folder
E id=F66 what="evaluate: unknown subcommand" file=- place=frobnicate value=- -- "$BIN/evaluate" frobnicate
E id=F90 what="evaluate report --jobs 0" file=- place=--jobs value="got 0" out=out/F90 -- "${EVR[@]}" --results res --out out/F90 --jobs 0
E id=F91 what="evaluate report --jobs many (not a number)" file=- place=--jobs value=many out=out/F91 -- "${EVR[@]}" --results res --out out/F91 --jobs many

# --- 11. outputs: existing file or folder in the way, read-only folder, full disk ---------------
EK=("$BIN/ekf-run" ref --model $M --tuning $T --paper $P --jobs 1 --quiet)
OB=("$BIN/observability" --model $M --data ref --paper $P --stride-ms 200 --jobs 1)
OL=("$BIN/fitmodel" openloop --model $M --vehicle $V --data ref --paper $P --jobs 1)
E id=W01 what="mbsim generate --out is a file" rc=1 file=a_file place="cannot create the folder" value="Not a directory" -- "${GEN[@]}" --out a_file
E id=W02 what="fitmodel fit -o under a file" rc=1 file=a_file/m.yaml place="cannot create folder a_file" value="Not a directory" -- "$BIN/fitmodel" fit --vehicle $V --out a_file/m.yaml --samples ''
E id=W03 what="fitmodel fit --samples under a file (the model is written first)" rc=1 file=a_file/s.csv place="cannot create folder a_file" value="Not a directory" out=out/W03 -- "$BIN/fitmodel" fit --vehicle $V --out out/W03/m.yaml --samples a_file/s.csv
E id=W04 what="tuneq -o under a file" rc=1 file=a_file/t.yaml place="cannot create folder a_file" value="Not a directory" -- "$BIN/tuneq" --model $M --sensors $S --data ref --out a_file/t.yaml --calibration-every 1 --no-optimise
E id=W05 what="ekf-run --out is a file" rc=1 file=a_file place="cannot create" value="Not a directory" -- "${EK[@]}" --out a_file
E id=W06 what="observability --out is a file" rc=1 file=a_file place="cannot create directories" value="Not a directory" -- "${OB[@]}" --out a_file
E id=W07 what="fitmodel openloop --out is a file" rc=1 file=a_file place="cannot create the folder" value="Not a directory" -- "${OL[@]}" --out a_file
E id=W08 what="evaluate report --out is a file" rc=1 file=a_file place="cannot create the folder" value="Not a directory" -- "${EVR[@]}" --results res --out a_file
E id=W09 what="evaluate table --csv under a file" rc=1 file=a_file/x.csv place="cannot create folder a_file" value="Not a directory" -- "$BIN/evaluate" table res/baseline --reference ref --csv a_file/x.csv
E id=W10 what="mbsim kinematics -o is a folder" rc=1 file=empty_folder place="it is a folder" value=- -- "$MBSIM" kinematics --vehicle $V -o empty_folder
E id=W11 what="mbsim perturb --out-dir is a file" needs=perturb rc=1 file=a_file/vehicle_p1.yaml place="cannot create folder a_file" value="Not a directory" -- "$MBSIM" perturb --vehicle $V --seed 3 --out-dir a_file
mkdir -p out/W12 && mkfifo out/W12/x.csv
E id=W12 what="evaluate table --csv is a FIFO (replaced by a regular file)" rc=1 file=out/W12/x.csv place="not a regular file" value=- out=out/W12 -- "$BIN/evaluate" table res/baseline --reference ref --csv out/W12/x.csv

# Read-only output folder (chmod 555). As root chmod does not stop writes: then the tools run as
# user nobody (setpriv), or the entries are skipped.
mkdir -p ro_probe && chmod 555 ro_probe
HAVE[nobody]=1 WHY_NOT[nobody]=""
AS=()
if (: >ro_probe/probe) 2>/dev/null; then
  rm -f ro_probe/probe
  if command -v setpriv >/dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null; then
    AS=(setpriv --reuid=65534 --regid=65534 --clear-groups)
    chmod a+x "$TMP"
    note "running as root: the read-only-folder entries run the tools as user nobody (setpriv)"
  else
    HAVE[nobody]=0
    WHY_NOT[nobody]="running as root (chmod 555 does not stop root's writes) and setpriv cannot switch to user nobody"
  fi
fi
chmod 755 ro_probe && rmdir ro_probe
mkdir -p rc && cp -r cfg models ref res rc/
for w in W20 W21 W22 W23 W24 W25 W26 W27 W28; do mkdir "rc/ro_$w"; done
chmod -R a+rX rc && chmod 555 rc/ro_*
RO=(rc=1 needs=nobody)
E id=W20 "${RO[@]}" out=rc/ro_W20 what="mbsim generate into a read-only folder" file=rc/ro_W20 place="cannot create files in it" value="Permission denied" prefix="mbsim: " \
  -- "${AS[@]}" "$MBSIM" generate --vehicle rc/$V --sensors rc/$S --scenarios rc/$SCN --out rc/ro_W20 --quiet --jobs 1
E id=W21 "${RO[@]}" out=rc/ro_W21 what="fitmodel fit into a read-only folder" file=rc/ro_W21/m.yaml place="cannot create rc/ro_W21/m.yaml.tmp" value="Permission denied" prefix="fitmodel: " \
  -- "${AS[@]}" "$BIN/fitmodel" fit --vehicle rc/$V --out rc/ro_W21/m.yaml --samples ''
E id=W22 "${RO[@]}" out=rc/ro_W22 what="tuneq into a read-only folder" file=rc/ro_W22/t.yaml place="cannot create rc/ro_W22/t.yaml.tmp" value="Permission denied" prefix="tuneq: " \
  -- "${AS[@]}" "$BIN/tuneq" --model rc/$M --sensors rc/$S --data rc/ref --out rc/ro_W22/t.yaml --calibration-every 1 --no-optimise
E id=W23 "${RO[@]}" out=rc/ro_W23 what="ekf-run into a read-only folder" file=rc/ro_W23/imu place="cannot create the folder" value="Permission denied" prefix="ekf-run: " \
  -- "${AS[@]}" "$BIN/ekf-run" rc/ref --model rc/$M --tuning rc/$T --paper rc/$P --out rc/ro_W23 --jobs 1 --quiet
E id=W24 "${RO[@]}" out=rc/ro_W24 what="observability into a read-only folder" file=rc/ro_W24/ranks.md place="cannot write" value="Permission denied" prefix="observability: " \
  -- "${AS[@]}" "$BIN/observability" --model rc/$M --data rc/ref --paper rc/$P --stride-ms 200 --out rc/ro_W24
E id=W25 "${RO[@]}" out=rc/ro_W25 what="fitmodel openloop into a read-only folder" file=rc/ro_W25 place="cannot create files in it" value="Permission denied" prefix="fitmodel: " \
  -- "${AS[@]}" "$BIN/fitmodel" openloop --model rc/$M --vehicle rc/$V --data rc/ref --paper rc/$P --out rc/ro_W25
E id=W26 "${RO[@]}" out=rc/ro_W26 what="evaluate report into a read-only folder" file=rc/ro_W26 place="cannot create files in it" value="Permission denied" prefix="evaluate: " \
  -- "${AS[@]}" "$BIN/evaluate" report --results rc/res --reference rc/ref --paper rc/$P --out rc/ro_W26
E id=W27 "${RO[@]}" out=rc/ro_W27 what="mbsim kinematics -o in a read-only folder" file=rc/ro_W27/k.csv place="cannot create rc/ro_W27/k.csv.tmp" value="Permission denied" prefix="mbsim: " \
  -- "${AS[@]}" "$MBSIM" kinematics --vehicle rc/$V -o rc/ro_W27/k.csv
E id=W28 "${RO[@]}" out=rc/ro_W28 what="mbsim perturb --out-dir read-only" needs=nobody,perturb file=rc/ro_W28/vehicle_p1.yaml place="cannot create rc/ro_W28/vehicle_p1.yaml.tmp" value="Permission denied" prefix="mbsim: " \
  -- "${AS[@]}" "$MBSIM" perturb --vehicle rc/$V --seed 3 --out-dir rc/ro_W28

# Full disk, simulated with `ulimit -f` (writes beyond the limit fail with EFBIG, SIGXFSZ ignored).
mkdir -p out/W30 && cp $REF out/W30/
E id=W30 what="full disk: mbsim generate --force over an existing file (64 KiB limit)" rc=1 limit=64 out=out/W30 file=out/W30/$ID place=- value="File too large" \
  -- "${GEN[@]}" --out out/W30 --force --jobs 1
E id=W31 what="full disk: fitmodel fit (4 KiB limit)" rc=1 limit=4 out=out/W31 file=out/W31/m.yaml place="write failed" value="File too large" \
  -- "$BIN/fitmodel" fit --vehicle $V --out out/W31/m.yaml --samples ''
E id=W32 what="full disk: tuneq (4 KiB limit)" rc=1 limit=4 out=out/W32 file=out/W32/t.yaml place="write failed" value="File too large" \
  -- "$BIN/tuneq" --model $M --sensors $S --data ref --out out/W32/t.yaml --calibration-every 1 --no-optimise --jobs 1
E id=W33 what="full disk: ekf-run (64 KiB limit)" rc=1 limit=64 out=out/W33 file=out/W33/imu place=- value="File too large" \
  -- "${EK[@]}" --out out/W33
E id=W34 what="full disk: observability (1 KiB limit)" rc=1 limit=1 out=out/W34 file=out/W34/ranks.md place="flush failed" value="File too large" \
  -- "${OB[@]}" --out out/W34
E id=W35 what="full disk: fitmodel openloop (1 KiB limit)" rc=1 limit=1 out=out/W35 file=out/W35/$ID place="cannot write the dataset" value="File too large" \
  -- "${OL[@]}" --out out/W35
E id=W36 what="full disk: evaluate report (1 KiB limit)" rc=1 limit=1 out=out/W36 file=out/W36/tables place="flush failed" value="File too large" \
  -- "${EVR[@]}" --results res --out out/W36
E id=W37 what="full disk: evaluate table --csv (1 KiB limit)" rc=1 limit=1 out=out/W37 file=out/W37/x.csv place="flush failed" value="File too large" \
  -- "$BIN/evaluate" table res/baseline --reference ref --csv out/W37/x.csv
E id=W38 what="full disk: mbsim kinematics -o (1 KiB limit)" rc=1 limit=1 out=out/W38 file=out/W38/k.csv place="write failed" value="File too large" \
  -- "$MBSIM" kinematics --vehicle $V --points 2000 -o out/W38/k.csv
E id=W39 what="full disk: mbsim perturb (1 KiB limit)" needs=perturb rc=1 limit=1 out=out/W39 file=out/W39/vehicle_p1.yaml place="failed" value="File too large" \
  -- "$MBSIM" perturb --vehicle $V --seed 3 --out-dir out/W39 --sets 2

# --- 12. scripts ---------------------------------------------------------------------------------
# The sweep scripts cd to the repository root: every path given to them is absolute.
A=$TMP
# sw <id> [--data|--models DIR]: the common options, with the results folder out/<id> (checked for
# partial output) and one of the inputs replaced.
sw() {
  local data=$A/ref models=$A/models
  [[ ${2:-} == --data ]] && data=$3
  [[ ${2:-} == --models ]] && models=$3
  SW=(--results "$A/out/$1" --data "$data" --models "$models" --bin "$BIN")
}
sw X01
E id=X01 what="sweep_noise.sh --jobs 0" file=- place=--jobs value="got '0'" out=out/X01 -- "$SCRIPTS/sweep_noise.sh" --jobs 0 "${SW[@]}"
sw X02 --data "$A/no_such_folder"
E id=X02 what="sweep_noise.sh --data missing" file="$A/no_such_folder" place=missing value=- out=out/X02 -- "$SCRIPTS/sweep_noise.sh" "${SW[@]}"
sw X03
E id=X03 what="sweep_tuning.sh --estimator foo" file=- place=--estimator value="got 'foo'" out=out/X03 -- "$SCRIPTS/sweep_tuning.sh" --estimator foo "${SW[@]}"
sw X04 --models "$A/empty_folder"
E id=X04 what="sweep_tuning.sh --models: a folder without the model and tuning" file="$A/empty_folder/reduced.yaml" place=missing value=- out=out/X04 -- "$SCRIPTS/sweep_tuning.sh" "${SW[@]}"
sw X05
E id=X05 what="sweep_perturbation.sh --sets 0" file=- place=--sets value="got '0'" out=out/X05 -- "$SCRIPTS/sweep_perturbation.sh" --sets 0 "${SW[@]}"
sw X06
E id=X06 what="sweep_perturbation.sh --vehicle missing" file="$A/in/no_such_vehicle.yaml" place=missing value=- out=out/X06 -- "$SCRIPTS/sweep_perturbation.sh" "${SW[@]}" --vehicle "$A/in/no_such_vehicle.yaml"
sw X07
E id=X07 what="sweep_perturbation.sh --vehicle with a zero mass" needs=perturb prefix="mbsim: " file="$A/in/v_zero_mass.yaml:" place="chassis.mass_kg: must be > 0" value="got 0" out=out/X07 \
  -- "$SCRIPTS/sweep_perturbation.sh" "${SW[@]}" --vehicle "$A/in/v_zero_mass.yaml" --sets 1
E id=X08 what="reproduce.sh --jobs 0" file=- place=--jobs value="got '0'" -- "$SCRIPTS/reproduce.sh" --jobs 0
E id=X09 what="reproduce.sh unknown argument" file=- place=--bogus value=- -- "$SCRIPTS/reproduce.sh" --bogus
E id=X10 what="test.sh --jobs 0" file=- place=--jobs value="got '0'" -- "$SCRIPTS/test.sh" --jobs 0 --dry-run
E id=X11 what="install_deps.sh unknown argument" prefix="install_deps: " file=- place=--bogus value=- -- "$SCRIPTS/install_deps.sh" --bogus
E id=X12 what="fuzz.sh --seconds 0" file=- place=--seconds value=0 -- "$SCRIPTS/fuzz.sh" --seconds 0 --no-build
E id=X13 what="fuzz.sh --targets foo" file=- place="unknown target" value="'foo'" -- "$SCRIPTS/fuzz.sh" --targets foo --no-build
E id=X14 what="fuzz.sh unknown argument" file=- place=--bogus value=- -- "$SCRIPTS/fuzz.sh" --bogus
E id=X15 what="fuzz.sh --jobs without a value" file=- place=--jobs value=- -- "$SCRIPTS/fuzz.sh" --no-build --jobs
E id=X16 what="bench_mbsim.sh with BUILD_DIR missing" prefix="bench_mbsim: " file="$A/no_such_folder" place=BUILD_DIR value=- -- env BUILD_DIR="$A/no_such_folder" "$SCRIPTS/bench_mbsim.sh"
E id=X47 what="bench_report.sh with RESULTS missing" prefix="bench_report: " file=- place="RESULTS=$A/no_such_folder: no such folder" value=- -- env RESULTS="$A/no_such_folder" EVALUATE="$BIN/evaluate" "$SCRIPTS/bench_report.sh"
PLOTS=(needs=plots out=out/plots)
E id=X17 "${PLOTS[@]}" what="plot_run.py: truncated reference" prefix="plot_run: " file=h/r_truncated/$ID.h5 place="cannot read as HDF5" value="eof = 300000" \
  -- "$PY" "$SCRIPTS/plot_run.py" h/r_truncated/$ID.h5 -o out/plots/x.png
E id=X18 "${PLOTS[@]}" what="plot_estimates.py: foreign estimate (a reference)" prefix="plot_estimates: " file=h/e_foreign/$ID.h5 place=format value='"ridesense-reference"' \
  -- "$PY" "$SCRIPTS/plot_estimates.py" $REF h/e_foreign/$ID.h5 -o out/plots/x.png
E id=X19 "${PLOTS[@]}" what="plot_openloop.py: truncated open-loop file" prefix="plot_openloop: " file=h/o_truncated/$ID.h5 place="cannot read as HDF5" value="eof = 20000" \
  -- "$PY" "$SCRIPTS/plot_openloop.py" $REF h/o_truncated/$ID.h5 -o out/plots/x.png
printf 'a,b\n1,2\n' >in/samples_bad.csv
E id=X20 "${PLOTS[@]}" what="plot_fit.py: CSV without the expected header" prefix="plot_fit: " file=in/samples_bad.csv place="header lacks" value="header: a,b" \
  -- "$PY" "$SCRIPTS/plot_fit.py" in/samples_bad.csv -o out/plots
E id=X21 needs=h5py out=out/fake what="make_fake_reference.py --duration -1" prefix="make_fake_reference" file=- place=--duration value=-1 \
  -- "$PY" "$SCRIPTS/make_fake_reference.py" out/fake/f.h5 --duration -1
sw X22
E id=X22 what="sweep_noise.sh --tuning missing" file="$A/in/no_such_tuning.yaml" place=missing value=- out=out/X22 \
  -- "$SCRIPTS/sweep_noise.sh" "${SW[@]}" --tuning "$A/in/no_such_tuning.yaml"
sw X23
E id=X23 what="sweep_perturbation.sh --tuning without a value" file=- place=--tuning value="needs a value" out=out/X23 \
  -- "$SCRIPTS/sweep_perturbation.sh" "${SW[@]}" --tuning
E id=X24 "${PLOTS[@]}" what="plot_road_psd.py: foreign estimate (a reference)" prefix="plot_road_psd: " file=h/e_foreign/$ID.h5 place=format value='"ridesense-reference"' \
  -- "$PY" "$SCRIPTS/plot_road_psd.py" $REF h/e_foreign/$ID.h5 -o out/plots/x.png
E id=X25 "${PLOTS[@]}" what="plot_road_time.py: foreign reference (an estimate)" prefix="plot_road_time: " file=h/r_foreign/$ID.h5 place=format value='"ridesense-estimate"' \
  -- "$PY" "$SCRIPTS/plot_road_time.py" h/r_foreign/$ID.h5 $EST -o out/plots/x.png
E id=X26 "${PLOTS[@]}" what="plot_road_psd.py --corner XX" prefix="plot_road_psd: " file=- place=--corner value="invalid choice: 'XX'" \
  -- "$PY" "$SCRIPTS/plot_road_psd.py" $REF $EST --corner XX -o out/plots/x.png
# remote mode (docs/sweeps.md, "Remote mode"): checked with the options, before anything is written
printf '2/node01\n' >in/nodes.txt
sw X41
E id=X41 what="sweep_noise.sh --remote with an absolute --results" file="'$A/out/X41'" place=--results value="relative to the repository root" out=out/X41 \
  -- "$SCRIPTS/sweep_noise.sh" "${SW[@]}" --remote "$A/in/nodes.txt"
sw X42
E id=X42 what="sweep_tuning.sh --ssh without --remote" file=- place=--ssh value="'ssh -p 2222'" out=out/X42 \
  -- "$SCRIPTS/sweep_tuning.sh" "${SW[@]}" --ssh "ssh -p 2222"
E id=X43 what="sweep_noise.sh --remote missing" file="$A/in/no_such_nodes.txt" place=--remote value=missing \
  -- "$SCRIPTS/sweep_noise.sh" --remote "$A/in/no_such_nodes.txt"
printf '# no host yet\n\n' >in/nodes_empty.txt
E id=X44 what="sweep_perturbation.sh --remote: a file without a host" file="$A/in/nodes_empty.txt" place=--remote value="no host" \
  -- "$SCRIPTS/sweep_perturbation.sh" --remote "$A/in/nodes_empty.txt"
E id=X45 what="sweep_tuning.sh --remote-workdir with '..'" file=- place=--remote-workdir value="got '../x'" \
  -- "$SCRIPTS/sweep_tuning.sh" --remote "$A/in/nodes.txt" --remote-workdir ../x
sw X46
E id=X46 what="sweep_noise.sh --remote-workdir without --remote" file=- place=--remote-workdir value="'/scratch/x'" out=out/X46 \
  -- "$SCRIPTS/sweep_noise.sh" "${SW[@]}" --remote-workdir /scratch/x

# --- 13. sensor logs (ekf-run --log / --stream, mbsim export-log) ------------------------------
# Good logs of the 1-run dataset in the three containers (mbsim export-log), then broken copies:
# CSV with sed/cut/awk, .mat and .h5 cut with head -c, a .mat variable of the wrong shape with
# h5py (a v7.3 .mat is an HDF5 file behind a 512-byte header). The logs name the vehicle
# 'paper_isa_2026' (the name in cfg/vehicle.yaml), which is not a file: every entry but K23 gives
# --vehicle. --stream entries read the log on stdin; the stream reports each problem on stderr and
# goes on, exiting 1 at the end if there was any (docs/logs.md), so their status is 1.
mkdir -p lg
for ext in csv mat h5; do
  run_capture setup/log_$ext "$MBSIM" export-log $REF -o lg/good.$ext
  expect_rc 0 "$RC" "setup: mbsim export-log -o lg/good.$ext" setup/log_$ext
done
LCSV=lg/good.csv
cut -d, -f1-3,5- $LCSV >in/l_no_acc_z.csv
grep -q 'acc_z' in/l_no_acc_z.csv && fail "test setup: cut left acc_z in in/l_no_acc_z.csv"
mk in/l_furlong.csv $LCSV -e 's/acc_x \[m\/s^2\]/acc_x [furlong]/'
# line 6 (the 4th sample, t = 0.03 s) given the time 0.005 s, after 0.02 s on line 5
awk -F, -v OFS=, 'NR == 6 { $1 = "0.005" } 1' $LCSV >in/l_backwards.csv
cmp -s $LCSV in/l_backwards.csv && fail "test setup: awk did not change $LCSV"
: >in/l_empty.csv
head -n 2 $LCSV >in/l_header_only.csv
head -c 12000 lg/good.mat >in/l_truncated.mat
head -c 12000 lg/good.h5 >in/l_truncated.h5
cp $LCSV in/l_log.txt
mk in/l_other_vehicle.csv $LCSV -e '1s/^# vehicle: paper_isa_2026$/# vehicle: other_car/'
# K23: ekf-run without --vehicle falls back to configs/vehicle.yaml of its working folder
mkdir -p kv/configs && cp $V kv/configs/vehicle.yaml && cp in/l_other_vehicle.csv kv/
if ((HAVE[h5py])); then
  "$PY" - lg/good.mat in/l_shape.mat <<'PYTHON' || fail "test setup: crafting the .mat with h5py failed"
import shutil, sys
import h5py
import numpy as np
src, dst = sys.argv[1:3]
shutil.copy(src, dst)
with h5py.File(dst, "r+") as f:
    # MATLAB's N x 3 is stored [3, N]: keep 2 of the 3 columns, MATLAB_class as libmatio writes it
    # (a 6-byte null-terminated string, written raw: a converted one reads back as "doubl")
    data = f["accelerometer"][()]
    del f["accelerometer"]
    d = f.create_dataset("accelerometer", data=data[:2])
    t = h5py.h5t.C_S1.copy()
    t.set_size(6)
    t.set_strpad(h5py.h5t.STR_NULLTERM)
    a = h5py.h5a.create(d.id, b"MATLAB_class", t, h5py.h5s.create(h5py.h5s.SCALAR))
    a.write(np.array(b"double", dtype="S6"), mtype=t)
PYTHON
fi
LK=("$BIN/ekf-run" --model $M --tuning $T --paper $P --vehicle $V --quiet)
E id=K01 what="CSV log: a required column missing (acc_z)" file=in/l_no_acc_z.csv:2: place="acc_z: the header has no such column" value="got columns time, acc_x, acc_y, gyro_x" out=out/K01 \
  -- "${LK[@]}" --log in/l_no_acc_z.csv --out out/K01
E id=K02 what="CSV log: an unknown unit ([furlong])" file=in/l_furlong.csv:2: place="acc_x: unknown unit" value="got [furlong]" out=out/K02 \
  -- "${LK[@]}" --log in/l_furlong.csv --out out/K02
E id=K03 what="CSV log: time goes backwards (the row and the one before named)" file=in/l_backwards.csv:6: place="time: time goes backwards" value="got 0.005 after 0.02 s (line 5)" out=out/K03 \
  -- "${LK[@]}" --log in/l_backwards.csv --out out/K03
E id=K04 what="CSV log: an empty file" file=in/l_empty.csv: place="(document): no header line" value="got an empty file" out=out/K04 \
  -- "${LK[@]}" --log in/l_empty.csv --out out/K04
E id=K05 what="CSV log: a header and no rows" file=in/l_header_only.csv:2: place="rows: no samples" value="got a header only" out=out/K05 \
  -- "${LK[@]}" --log in/l_header_only.csv --out out/K05
E id=K06 what="MATLAB v7.3 log truncated (head -c 12000)" file=in/l_truncated.mat: place="(document): truncated or corrupt MATLAB v7.3 file" value="truncated file" out=out/K06 \
  -- "${LK[@]}" --log in/l_truncated.mat --out out/K06
E id=K07 what="MATLAB v7.3 log: accelerometer N x 2 (h5py)" needs=h5py file=in/l_shape.mat: place="accelerometer: wrong shape or class" value="got 101 x 2 double" out=out/K07 \
  -- "${LK[@]}" --log in/l_shape.mat --out out/K07
E id=K08 what="HDF5 log truncated (head -c 12000)" file=in/l_truncated.h5: place="cannot open" value="eof = 12000" out=out/K08 \
  -- "${LK[@]}" --log in/l_truncated.h5 --out out/K08
E id=K09 what="a reference file given as the log" file=$REF: place='attribute "format"' value='"ridesense-reference", expected "ridesense-log"' out=out/K09 \
  -- "${LK[@]}" --log $REF --out out/K09
E id=K10 what="a log with an unknown extension (.txt)" file=in/l_log.txt: place="(document): unknown log container" value="got extension '.txt'" out=out/K10 \
  -- "${LK[@]}" --log in/l_log.txt --out out/K10
E id=K11 what="a missing log" file=in/no_such_log.csv: place="(document): cannot read the file" value="got no such file" out=out/K11 \
  -- "${LK[@]}" --log in/no_such_log.csv --out out/K11
E id=K12 what="a log folder without logs" file=empty_folder: place="no .csv, .h5 or .mat log" value=- out=out/K12 \
  -- "${LK[@]}" --log empty_folder --out out/K12
E id=K13 what="a good log and a bad one: nothing is filtered, nothing written" file=in/l_backwards.csv:6: place="time: time goes backwards" value="got 0.005" out=out/K13 \
  -- "${LK[@]}" --log $LCSV in/l_backwards.csv --out out/K13
E id=K14 what="ekf-run --log --lead-in -1" file=- place=--lead-in value="got -1" out=out/K14 -- "${LK[@]}" --log $LCSV --out out/K14 --lead-in -1
E id=K15 what="ekf-run --log --accel-range 0" file=- place=--accel-range value="got 0" out=out/K15 -- "${LK[@]}" --log $LCSV --out out/K15 --accel-range 0
E id=K16 what="ekf-run --log --gyro-range -1" file=- place=--gyro-range value="got -1" out=out/K16 -- "${LK[@]}" --log $LCSV --out out/K16 --gyro-range -1
E id=K17 what="ekf-run --log --export foo" file=- place=--export value=foo out=out/K17 -- "${LK[@]}" --log $LCSV --out out/K17 --export foo
E id=K18 what="ekf-run --log --imu-position with a nan" file=- place=--imu-position value="got nan" out=out/K18 -- "${LK[@]}" --log $LCSV --out out/K18 --imu-position 0.3 nan 0.1
E id=K19 what="ekf-run --log --imu-rotation-deg with an inf" file=- place=--imu-rotation-deg value="got inf" out=out/K19 -- "${LK[@]}" --log $LCSV --out out/K19 --imu-rotation-deg 0 0 inf
E id=K20 what="ekf-run --log --smoother rts (not supported with logs)" file=- place="--smoother with --log/--stream: not supported" value=- out=out/K20 -- "${LK[@]}" --log $LCSV --out out/K20 --smoother rts
E id=K21 what="ekf-run --log and --stream" file=- place="--log excludes --stream" value=- out=out/K21 -- "${LK[@]}" --log $LCSV --out out/K21 --stream
E id=K22 what="a log of another vehicle than the --vehicle file" file=in/l_other_vehicle.csv: place="the log is of vehicle 'other_car'" value="is 'paper_isa_2026'" out=out/K22 \
  -- "${LK[@]}" --log in/l_other_vehicle.csv --out out/K22
E id=K23 what="a log of another vehicle than configs/vehicle.yaml (no --vehicle)" prefix="ekf-run: " file=l_other_vehicle.csv: place="the log is of vehicle 'other_car'" value="configs/vehicle.yaml is 'paper_isa_2026'" out=kv/out \
  -- env -C kv "$BIN/ekf-run" --model ../$M --tuning ../$T --paper ../$P --quiet --log l_other_vehicle.csv --out out
LS=("$BIN/ekf-run" --model $M --tuning $T --paper $P --vehicle $V --quiet --stream)
E id=K24 what="ekf-run --stream: time goes backwards (reported, the stream goes on: exit 1)" rc=1 stdin=in/l_backwards.csv prefix="ekf-run --stream: " file=stdin:6: place="time: time goes backwards" value="got 0.005 after 0.02 s (line 5)" \
  -- "${LS[@]}"
E id=K25 what="ekf-run --stream: an empty stream" rc=1 stdin=in/l_empty.csv prefix="ekf-run --stream: " file=stdin: place="no header line" value="0 lines read" \
  -- "${LS[@]}"
E id=K26 what="ekf-run --stream: an unknown unit in the header" rc=1 stdin=in/l_furlong.csv prefix="ekf-run --stream: " file=stdin:2: place="acc_x: unknown unit" value="got [furlong]" \
  -- "${LS[@]}"
E id=K27 what="ekf-run --stream --smoother rts" file=- place="--smoother with --log/--stream: not supported" value=- stdin=$LCSV -- "${LS[@]}" --smoother rts
EXL=("$MBSIM" export-log)
E id=K30 what="mbsim export-log --rate 300 (does not divide 1000 Hz)" file=$REF place=--rate value="300 Hz does not divide the truth rate 1000 Hz" out=out/K30 -- "${EXL[@]}" $REF -o out/K30/log.csv --rate 300
E id=K31 what="mbsim export-log --rate 0" file=- place=--rate value="got 0" out=out/K31 -- "${EXL[@]}" $REF -o out/K31/log.csv --rate 0
E id=K32 what="mbsim export-log --drop-fraction 0.7" file=- place=--drop-fraction value="got 0.7" out=out/K32 -- "${EXL[@]}" $REF -o out/K32/log.csv --drop-fraction 0.7
E id=K33 what="mbsim export-log --noise-scale -1" file=- place=--noise-scale value="got -1" out=out/K33 -- "${EXL[@]}" $REF -o out/K33/log.csv --noise-scale -1
E id=K34 what="mbsim export-log --imu-position with a nan" file=- place=--imu-position value="got nan" out=out/K34 -- "${EXL[@]}" $REF -o out/K34/log.csv --imu-position 0.3 nan 0.1
E id=K35 what="mbsim export-log --drops maybe" file=- place=--drops value=maybe out=out/K35 -- "${EXL[@]}" $REF -o out/K35/log.csv --drops maybe
E id=K36 what="mbsim export-log of a log (HDF5), not a reference" file=lg/good.h5: place='attribute "format"' value='"ridesense-log", expected "ridesense-reference"' out=out/K36 -- "${EXL[@]}" lg/good.h5 -o out/K36/log.csv
E id=K37 what="mbsim export-log of a CSV log, not a reference" file=$LCSV: place="not an HDF5 file" value="file signature not found" out=out/K37 -- "${EXL[@]}" $LCSV -o out/K37/log.csv
E id=K38 what="mbsim export-log of an estimate, not a reference" file=$EST: place='attribute "format"' value='"ridesense-estimate", expected "ridesense-reference"' out=out/K38 -- "${EXL[@]}" $EST -o out/K38/log.csv
E id=K39 what="mbsim export-log of a missing file" file=in/no_such_reference.h5: place="no such file" value=- out=out/K39 -- "${EXL[@]}" in/no_such_reference.h5 -o out/K39/log.csv
E id=K40 what="mbsim export-log -o with an unknown extension (.txt)" file=out/K40/log.txt: place="(document): unknown log container" value="got extension '.txt'" out=out/K40 -- "${EXL[@]}" $REF -o out/K40/log.txt
E id=K41 what="mbsim export-log -o under a file (a failed write: exit 1)" rc=1 file=a_file/log.csv place="cannot create folder a_file" value="Not a directory" -- "${EXL[@]}" $REF -o a_file/log.csv
E id=K42 what="mbsim export-log --truth under a file (a failed write: exit 1)" rc=1 file=a_file/t.yaml place="cannot create folder a_file" value="Not a directory" out=out/K42 \
  -- "${EXL[@]}" $REF -o out/K42/log.csv --truth a_file/t.yaml

# --- 14. comfort (evaluate comfort) and seat points ---------------------------------------------
# The seats of the vehicle file (seats: name, position_m; lib/io/config_loader.cpp,
# vehicle::check_seat_point) broken with sed on a copy of cfg/vehicle.yaml (its seats: a driver,
# seats[0] on line QD, and a rear passenger, seats[1] on line QP), read by mbsim static or
# evaluate comfort; then evaluate comfort's own inputs and flags (apps/evaluate.cpp,
# lib/pipeline/comfort_eval.cpp). The catalogue's runs are 1 s long, shorter than the 5 s (2 periods of f1 = 0.4 Hz) the ISO 2631-1
# weightings need (lib/comfort/weighting.cpp): a good evaluate comfort of them stops there (Q08,
# Q09), so every other entry shows a check made before the metrics.
QD=$(line $V '^  - \{name: driver,') QP=$(line $V '^  - \{name: rear_passenger,')
[[ -n $QD && -n $QP ]] || fail "test setup: cfg/vehicle.yaml has no driver and rear_passenger seats (did the file change?)"
mk in/v_seat_z.yaml $V -e 's/name: rear_passenger, position_m: \[-0.75, -0.37, 0.22\]/name: rear_passenger, position_m: [-0.75, -0.37, 4.5]/'
mk in/v_seat_twice.yaml $V -e 's/name: rear_passenger,/name: driver,/'
mk in/v_seat_no_position.yaml $V -e 's/{name: rear_passenger, position_m: \[-0.75, -0.37, 0.22\]}/{name: rear_passenger}/'
mk in/v_seat_not_map.yaml $V -e 's/{name: rear_passenger, position_m: \[-0.75, -0.37, 0.22\]}/rear_passenger/'
mk in/v_seat_nan.yaml $V -e 's/position_m: \[0.10, 0.37, 0.20\]/position_m: [0.10, .nan, 0.20]/'
# shellcheck disable=SC2016  # sed's $ (the last line), not a shell expansion
mk in/v_seats_scalar.yaml $V -e '/^seats:/,$d' && echo "seats: driver" >>in/v_seats_scalar.yaml
# shellcheck disable=SC2016  # sed's $ (the last line)
mk in/v_no_seats.yaml $V -e '/^seats:/,$d'
mk in/v_other_name.yaml $V -e 's/^name: .*/name: other_car/'
QS=$(line $V '^seats:')
if ((HAVE[h5py])); then
  # an estimate whose time axis is stretched tenfold: 1001 samples over 10 s, 100 Hz
  mkdir -p h/q_slow && cp $EST h/q_slow/
  "$PY" - h/q_slow/$ID.h5 <<'PYTHON' || fail "test setup: crafting the 100 Hz estimate with h5py failed"
import sys
import h5py
with h5py.File(sys.argv[1], "r+") as f:
    t = f["estimate/time"]
    t[...] = t[()] * 10.0
PYTHON
fi
EC=("$BIN/evaluate" comfort --reference ref --model $M)
E id=Q01 what="a seat point outside any plausible body (seats[1].position_m z = 4.5)" file=in/v_seat_z.yaml:$QP: place="seats[1].position_m: outside any plausible body" value="z = 4.5 m" \
  -- "$MBSIM" static --vehicle in/v_seat_z.yaml
E id=Q02 what="a seat name given twice" file=in/v_seat_twice.yaml:$QP: place="seats[1].name: seat name given twice" value="got 'driver'" \
  -- "${EC[@]}" --vehicle in/v_seat_twice.yaml $EST
E id=Q03 what="a seat without position_m" file=in/v_seat_no_position.yaml:$QP: place="seats[1].position_m: missing required key" value="got nothing" \
  -- "$MBSIM" static --vehicle in/v_seat_no_position.yaml
E id=Q04 what="a seats entry that is not a map (a bare name)" file=in/v_seat_not_map.yaml:$QP: place="seats[1]: not a map" value="got rear_passenger" \
  -- "${EC[@]}" --vehicle in/v_seat_not_map.yaml $EST
E id=Q05 what="seats not a list (a bare name)" file=in/v_seats_scalar.yaml:$QS: place="seats: not a sequence" value="got driver" \
  -- "$MBSIM" static --vehicle in/v_seats_scalar.yaml
E id=Q06 what="a seat coordinate .nan" file=in/v_seat_nan.yaml:$QD: place="seats[0].position_m[1]: not finite" value="got .nan" \
  -- "${EC[@]}" --vehicle in/v_seat_nan.yaml $EST
E id=Q07 what="evaluate comfort with a vehicle file without seats" file=in/v_no_seats.yaml: place="the vehicle file has no seats" value=- out=out/Q07 \
  -- "${EC[@]}" --vehicle in/v_no_seats.yaml $EST --csv out/Q07/comfort.csv --runs-csv out/Q07/runs.csv
E id=Q08 what="a run shorter than the weightings' 5 s (the reference's 1 s truth)" file=$REF: place="seat 'driver'" value="record of 1.001 s (1001 samples) is shorter than 5 s" out=out/Q08 \
  -- "${EC[@]}" --vehicle $V $EST --series-dir out/Q08/series --csv out/Q08/comfort.csv --runs-csv out/Q08/runs.csv
E id=Q09 what="a run shorter than 5 s, --estimates-only (the estimate's 1 s)" file=$EST: place="seat 'driver'" value="record of 1.001 s (1001 samples) is shorter than 5 s" out=out/Q09 \
  -- "$BIN/evaluate" comfort --estimates-only --model $M --vehicle $V $EST --runs-csv out/Q09/runs.csv
E id=Q10 what="an estimate sampled at 100 Hz (below the 179.6 Hz of Wk and Wd; h5py)" needs=h5py file=h/q_slow/$ID.h5: place="seat 'driver'" value="sample rate 100 Hz is below 179.5939277 Hz" \
  -- "$BIN/evaluate" comfort --estimates-only --model $M --vehicle $V h/q_slow/$ID.h5
E id=Q11 what="evaluate comfort --speed -1" file=- place=--speed value="got -1)" -- "${EC[@]}" --vehicle $V $EST --speed -1
E id=Q12 what="evaluate comfort --speed -1e-9 (the value as typed)" file=- place=--speed value="got -1e-9" -- "${EC[@]}" --vehicle $V $EST --speed -1e-9
E id=Q13 what="evaluate comfort --group-by foo" file=- place=--group-by value=foo -- "${EC[@]}" --vehicle $V $EST --group-by foo
E id=Q14 what="evaluate comfort --reference: a missing folder" file=in/no_such_reference_folder: place="not a folder of reference files" value=- \
  -- "$BIN/evaluate" comfort --reference in/no_such_reference_folder --model $M --vehicle $V $EST
E id=Q15 what="a reference of another vehicle than the --vehicle file (its name differs)" file=$REF: place="the run is of vehicle 'paper_isa_2026'" value="the seats are of 'other_car'" \
  -- "${EC[@]}" --vehicle in/v_other_name.yaml $EST
E id=Q16 what="evaluate comfort --series-dir is a file (a failed write: exit 1)" rc=1 file=a_file place="--series-dir a_file: cannot create the folder" value="Not a directory" \
  -- "${EC[@]}" --vehicle $V $EST --series-dir a_file

check_all
echo "cli_catalogue: $N_ENTRIES entries: $N_PASSED passed, $N_GAPS known gaps reported, $N_SKIPPED skipped ($((SECONDS - T0)) s)"
