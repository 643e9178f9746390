#!/usr/bin/env bash
# Install the Debian 12 packages ridesense needs to build, test and plot.
#
#   scripts/install_deps.sh           install whatever is missing (idempotent)
#   scripts/install_deps.sh --check   only report what is missing; exit 1 if anything is
#
# A package counts as present when dpkg reports it "installed". apt-get update runs only when
# something has to be installed. Root runs apt-get directly; anyone else needs sudo.
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=lib/common.sh
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/lib/common.sh"

readonly TAG=install_deps
readonly PACKAGES=(
  # build tools
  cmake g++ make pkg-config
  # libraries (SPEC.md section 11)
  libeigen3-dev libsundials-dev libyaml-cpp-dev libcli11-dev libhdf5-dev
  libgtest-dev libbenchmark-dev libmatio-dev
  # drivers and plots (scripts/)
  parallel python3-matplotlib python3-h5py python3-numpy time
  # remote mode of the sweeps (docs/sweeps.md): parallel copies files with rsync
  rsync
)

usage() {
  cat <<EOF
usage: scripts/install_deps.sh [--check] [-h|--help]

Installs the missing ones of these Debian packages with apt-get:
  ${PACKAGES[*]}

  --check     report missing packages only, install nothing; exit 1 if any is missing
  -h, --help  show this help
EOF
}

check_only=0
while (($# > 0)); do
  case "$1" in
    --check) check_only=1 ;;
    -h | --help)
      usage
      exit 0
      ;;
    *)
      rs_log "${TAG}" "unknown argument '$1' (try --help)"
      exit 2
      ;;
  esac
  shift
done

export DEBIAN_FRONTEND=noninteractive

command -v dpkg-query >/dev/null 2>&1 ||
  rs_die "${TAG}" "dpkg-query not found: this script supports Debian (12) and derivatives only"

# is_installed <package>: dpkg status "<want> ok installed" (e.g. "install ok installed",
# "hold ok installed"). A removed package keeps "deinstall ok config-files": not installed.
# One line per architecture for multi-arch packages; any installed one will do.
is_installed() {
  local status
  status="$(dpkg-query -W -f='${Status}\n' "$1" 2>/dev/null)" || return 1
  grep -Eq '^[a-z]+ ok installed$' <<<"${status}"
}

missing_packages() {
  local pkg
  for pkg in "${PACKAGES[@]}"; do
    is_installed "${pkg}" || printf '%s\n' "${pkg}"
  done
}

mapfile -t missing < <(missing_packages)

if ((${#missing[@]} == 0)); then
  echo "${TAG}: all ${#PACKAGES[@]} packages present"
  exit 0
fi

if ((check_only)); then
  echo "${TAG}: missing ${#missing[@]} of ${#PACKAGES[@]} packages: ${missing[*]}"
  exit 1
fi

# Privileges: root runs apt-get itself; otherwise sudo, which resets the environment, so the
# frontend setting goes through env(1).
if ((EUID == 0)); then
  as_root=(env DEBIAN_FRONTEND=noninteractive)
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo env DEBIAN_FRONTEND=noninteractive)
else
  rs_die "${TAG}" "missing packages (${missing[*]}) and not root and no sudo: run as root: apt-get install -y --no-install-recommends ${missing[*]}"
fi

# Wait for a dpkg lock held by another apt (e.g. unattended-upgrades) instead of failing at once.
readonly APT_OPTIONS=(-o DPkg::Lock::Timeout=300)

echo "${TAG}: installing: ${missing[*]}"
"${as_root[@]}" apt-get "${APT_OPTIONS[@]}" update ||
  rs_die "${TAG}" "apt-get update failed (see above)"
"${as_root[@]}" apt-get "${APT_OPTIONS[@]}" install -y --no-install-recommends "${missing[@]}" ||
  rs_die "${TAG}" "apt-get install failed for: ${missing[*]} (see above)"

# Trust dpkg, not apt-get's exit status alone.
mapfile -t still_missing < <(missing_packages)
if ((${#still_missing[@]} > 0)); then
  rs_die "${TAG}" "still missing after apt-get install: ${still_missing[*]}"
fi
echo "${TAG}: all ${#PACKAGES[@]} packages present"
