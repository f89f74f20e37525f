#!/usr/bin/env bash
# tools/install_deps.sh: install the Debian packages qloss needs that are missing (as root, or
# through sudo). Sourced by test.sh and demo.sh; does nothing when everything is there.
# `qloss_install_deps mpi`, or QLOSS_MPI=1 in the environment: also Open MPI, for qloss-mpi.
# `qloss_install_deps browser`: also Chromium, which tests/tools/test_report.cpp opens qloss report's
# page in (headless; the test skips without it). Both words may be given.
qloss_install_deps() {
  local packages=(cmake make g++ libeigen3-dev doctest-dev libtinyobjloader-dev file) word
  if [ "${QLOSS_MPI:-0}" = 1 ]; then packages+=(libopenmpi-dev openmpi-bin); fi
  for word in "$@"; do
    case "$word" in
      mpi) packages+=(libopenmpi-dev openmpi-bin) ;;
      browser) packages+=(chromium) ;;
    esac
  done
  local missing=() p
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}
