#!/usr/bin/env bash
# The test suite, from a fresh Debian 12 machine: installs the Debian packages Partita needs
# (tools/debian-packages.txt), configures and builds (build/), and runs every test with CTest.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/tools/setup.sh"
build=${PARTITA_BUILD:-$here/build}
# gmsh keeps state in $HOME and matplotlib in ~/.cache: give the tests throw-away ones.
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export HOME="$scratch/home" MPLCONFIGDIR="$scratch/mpl" XDG_CACHE_HOME="$scratch/cache"
mkdir -p "$HOME" "$MPLCONFIGDIR" "$XDG_CACHE_HOME"
cd "$build"
ctest --output-on-failure -j2 --timeout 600 "$@"
