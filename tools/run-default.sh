#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs the Debian packages Partita needs,
# configures and builds, then runs the default coupled case (the 1D elastic tube, serial-implicit
# with IQN-ILS). Extra arguments go to `fsi run` (e.g. --set coupling.acceleration.kind=aitken).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/tools/setup.sh"
build=${PARTITA_BUILD:-$here/build}
exec "$build/bin/fsi" run "$here/cases/elastic_tube_1d" "$@"
