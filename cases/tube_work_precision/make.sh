#!/bin/bash
# Regenerates cases/tube_work_precision/{work_precision.png,work_precision.csv}: the 1D tube
# (its non-reflecting outlet, a stiffer wall E = 1e8 Pa so that explicit coupling has stable
# points: the coupler's stability probe gives |lambda| = 0.23 at dt = 0.005 s, 0.49 at 0.0025 s
# and 1.1 at 0.00125 s), relative L2 error of the interface pressure over all common times
# against a fine reference run of our own, against wall time, for explicit coupling and Gauss-Seidel with
# no acceleration, Aitken and IQN-ILS, over window sizes. Run folders go to $SWEEPS (default:
# cases/tube_work_precision/sweeps, gitignored). About 2 minutes; the points run one at a time
# (--jobs 1) so that their wall times are not disturbed by each other.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
fsi="${FSI:-$root/build/bin/fsi}"
sweeps="${SWEEPS:-$here/sweeps}"
mkdir -p "$sweeps"

# The tube's own case (non-reflecting outlet) with a stiffer wall; the outlet's wave speed moves
# with the wall, c = sqrt(E h / (2 rho r0)).
case_file="$root/cases/elastic_tube_1d/case.toml"
E=1e8
C=$(/usr/bin/python3 -c "import math; print(math.sqrt($E * 1.0 / (2 * 1.0 * 0.5641895835477563)))")
DT=0.04,0.02,0.01,0.005,0.0025,0.00125
common=(--set participants.solid.settings.young_modulus=$E
        --set participants.fluid.settings.outlet_wave_speed=$C --set run.end_time=1.0)

# The reference: IQN-ILS, a window 8 times smaller than the smallest swept, tolerance 1e-8 (1e-10 is below the solvers' round-off: the reference window 161 stalled at 1e-9).
ref="$sweeps/reference"
if [ ! -f "$ref/summary.json" ] || ! grep -q '"status": "completed"' "$ref/summary.json"; then
  rm -rf "$ref"
  "$fsi" run "$case_file" --quiet --run-dir "$ref" "${common[@]}" \
    --set run.window_size=0.00015625 --set coupling.acceleration.kind=iqn-ils \
    --set 'coupling.convergence=[{field = "pressure", kind = "relative", limit = 1e-8}, {field = "area", kind = "relative", limit = 1e-8}]' \
    --set coupling.max_iterations=200
fi

"$fsi" sweep "$case_file" --jobs 1 --out "$sweeps/implicit" "${common[@]}" \
  --vary coupling.acceleration.kind=none,aitken,iqn-ils --vary run.window_size=$DT \
  --set coupling.on_max_iterations=continue

"$fsi" sweep "$case_file" --jobs 1 --out "$sweeps/explicit" "${common[@]}" \
  --vary run.window_size=$DT \
  --set coupling.scheme=serial-explicit --set coupling.max_iterations=1

"$fsi" chart work-precision "$sweeps/explicit" "$sweeps/implicit" --reference "$ref" \
  --field pressure --group method --label run.window_size --out "$here/work_precision.png"

# The sweep folders' own pages (results tables, outcome charts; not committed).
"$fsi" report "$sweeps/implicit" >/dev/null
"$fsi" report "$sweeps/explicit" >/dev/null
