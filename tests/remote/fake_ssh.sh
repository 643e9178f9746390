#!/usr/bin/env bash
# A stand-in for ssh (GNU parallel's --ssh, rsync's -e) that runs the command on this machine,
# in a folder of its own for each "host", so that the remote-mode sweeps (docs/sweeps.md, "Remote
# mode") are tested without a network (tests/remote/sweep_remote.sh):
#
#   fake_ssh.sh <hosts folder> [ssh options] <host> [--] <command words...>
#
# runs the command words, joined by spaces as ssh joins them, with bash -c in
# <hosts folder>/<host>/ (made if missing), with HOME there, TMPDIR=<hosts folder>/<host>/tmp and
# an environment of PATH, HOME, SHELL, TMPDIR and LANG only (ssh does not carry the caller's
# environment either). The "remote" thus sees the local files only as far as the command names
# them by absolute path: the sweeps' remote mode names every file by a path relative to the
# work folder, so what a job reads must have come through parallel's transfer (rsync over this
# same stand-in). Every call is appended to <hosts folder>/<host>.calls (one line: the command).
# Options of ssh that take a value are skipped with their value; -l user and -p port are ignored.
#
# FAKE_SSH_FAIL_RETURN=<text> (in the caller's environment) makes every call that sends files
# back (rsync --server --sender, i.e. parallel's --return) and whose command contains <text> fail
# with status 255 before copying anything, as a connection lost at the end of a job would.
set -euo pipefail
(($# >= 2)) || { echo "usage: fake_ssh.sh <hosts folder> [ssh options] <host> [command...]" >&2; exit 255; }
hosts=$1
shift
while (($# > 0)); do
  case "$1" in
    -[BbcDEeFIiJLlmOoPpQRSWw]) shift 2 ;;
    -[BbcDEeFIiJLlmOoPpQRSWw]?*) shift ;;
    -*) shift ;;
    *) break ;;
  esac
done
(($# >= 1)) || { echo "fake_ssh.sh: no host" >&2; exit 255; }
host=$1
shift
[[ ${1:-} == -- ]] && shift
[[ $host =~ ^[A-Za-z0-9._-]+$ ]] || { echo "fake_ssh.sh: bad host name '$host'" >&2; exit 255; }
dir=$hosts/$host
mkdir -p "$dir/tmp"
printf '%s\n' "$*" >>"$hosts/$host.calls"
if [[ -n ${FAKE_SSH_FAIL_RETURN:-} && "$*" == *"--sender"* && "$*" == *"$FAKE_SSH_FAIL_RETURN"* ]]; then
  echo "fake_ssh.sh: $host: connection lost (FAKE_SSH_FAIL_RETURN=$FAKE_SSH_FAIL_RETURN)" >&2
  exit 255
fi
cd "$dir"
exec env -i PATH="$PATH" HOME="$dir" SHELL=/bin/bash TMPDIR="$dir/tmp" LANG=C bash -c "$*"
