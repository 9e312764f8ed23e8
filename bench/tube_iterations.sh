#!/usr/bin/env bash
# Coupling iterations per window on the 1D elastic tube (reference parameters, relative
# tolerance 1e-5 on both fields, 100 windows), for each acceleration and both orders of the
# serial scheme, with the wall-time split. Prints a Markdown table for BENCHMARKS.md.
#   bash bench/tube_iterations.sh [build folder]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
fsi=$build/bin/fsi
case_dir=$here/cases/elastic_tube_1d
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

field() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

row() {  # label, then --set arguments
  local label=$1; shift
  local dir=$out/run-$RANDOM$RANDOM
  local sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  if "$fsi" run "$case_dir" --quiet --run-dir "$dir" "${sets[@]}" >"$dir.log" 2>&1; then
    local s=$dir/summary.json
    printf '| %s | %s | %s | %s | %.3f | %.2f |\n' "$label" "$(field "$s" mean_iterations)" \
      "$(field "$s" max_iterations_in_a_window)" "$(field "$s" windows_not_converged)" \
      "$(field "$s" wall_seconds)" "$(field "$s" outside_solvers_fraction)"
  else
    printf '| %s | failed: %s |||||\n' "$label" "$(tail -1 "$dir.log" | cut -c1-120)"
  fi
}

aitken=(coupling.acceleration.kind=aitken)
echo "| scheme, acceleration | mean iterations | max | windows not converged | wall s | outside solvers |"
echo "|---|---|---|---|---|---|"
row "serial-implicit solid first, IQN-ILS (default case)"
row "serial-implicit fluid first, IQN-ILS" coupling.first=fluid coupling.second=solid
row "serial-implicit solid first, IQN-ILS, no reuse" coupling.acceleration.iqn-ils.reused_windows=0
row "serial-implicit solid first, Aitken" "${aitken[@]}"
row "serial-implicit fluid first, Aitken" "${aitken[@]}" coupling.first=fluid coupling.second=solid
row "parallel-implicit, IQN-ILS" coupling.scheme=parallel-implicit
imvj=(coupling.acceleration.kind=iqn-imvj)
row "serial-implicit solid first, IQN-IMVJ restart svd, chunk 8 (case table)" "${imvj[@]}"
row "serial-implicit solid first, IQN-IMVJ restart zero, chunk 8" "${imvj[@]}" \
  coupling.acceleration.iqn-imvj.restart=zero
row "serial-implicit solid first, IQN-IMVJ restart none (dense J)" "${imvj[@]}" \
  coupling.acceleration.iqn-imvj.restart=none
row "parallel-implicit, IQN-IMVJ restart svd" "${imvj[@]}" coupling.scheme=parallel-implicit
