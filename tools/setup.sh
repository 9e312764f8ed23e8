#!/usr/bin/env bash
# Install the missing Debian packages from tools/debian-packages.txt, then configure and build
# Partita into build/ (or $PARTITA_BUILD). Idempotent: a second call only rebuilds what changed.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PARTITA_BUILD:-$here/build}

mapfile -t pkgs < <(grep -vE '^\s*(#|$)' "$here/tools/debian-packages.txt")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: installing packages needs root (apt-get); run as root or install: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=${PARTITA_BUILD_TYPE:-Release} ${PARTITA_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j2
