#!/bin/bash
# Regenerates cases/tube_stability_map/{stability_map.png,stability_map.csv}: the 1D tube with a
# fixed-pressure outlet, wall stiffness E against window size dt, for explicit coupling and for
# Gauss-Seidel with no acceleration, Aitken and IQN-ILS, with the derived boundaries
# (docs/tube_stability.md). Run folders go to $SWEEPS (default: cases/tube_stability_map/sweeps,
# gitignored). About 3 minutes on 2 cores.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
fsi="${FSI:-$root/build/bin/fsi}"
sweeps="${SWEEPS:-$here/sweeps}"
jobs="${JOBS:-2}"
mkdir -p "$sweeps"

# The closed form needs a fixed-pressure outlet. `--set` cannot remove a key, and the fluid
# refuses outlet_wave_speed with that outlet, so the case is the tube's case file with that one
# line removed and the outlet switched (everything else as cases/elastic_tube_1d/case.toml).
case_file="$sweeps/case-fixed-pressure.toml"
sed -e '/^outlet_wave_speed[[:space:]]*=/d' \
    -e 's/^outlet = "non-reflecting"/outlet = "fixed-pressure"/' \
    "$root/cases/elastic_tube_1d/case.toml" > "$case_file.new"
grep -q '^outlet = "fixed-pressure"' "$case_file.new" || { echo "make.sh: could not switch the outlet" >&2; exit 1; }
if ! cmp -s "$case_file.new" "$case_file"; then mv "$case_file.new" "$case_file"; else rm "$case_file.new"; fi

# Grid: dt from 0.0025 to 0.04 s (factor sqrt 2), E from 1e4 to 1e8 Pa (factor 10^(1/4)).
DT=0.0025,0.0035355,0.005,0.0070711,0.01,0.014142,0.02,0.028284,0.04
E=$(/usr/bin/python3 -c 'print(",".join("%.4g" % 10**(4 + k/4) for k in range(17)))')
# Implicit: 20 windows each (end_time moves with dt), max 100 iterations, never stop early.
END_IMPL=$(/usr/bin/python3 -c "print(','.join('%.8g' % (20*float(d)) for d in '$DT'.split(',')))")
# Explicit: 60 windows from a kick (uniform initial pressure 100 m^2/s^2 against the outlet's 0)
# with a steady inlet, so that a stable run relaxes and an unstable one grows: chart.py marks a
# completed explicit run unstable when the second difference of the pressure between windows
# still grows over the last 20 windows (a pulsating inlet would hide that in its own signal).
END_EXPL=$(/usr/bin/python3 -c "print(','.join('%.8g' % (60*float(d)) for d in '$DT'.split(',')))")

"$fsi" sweep "$case_file" --jobs "$jobs" --out "$sweeps/implicit" \
  --vary coupling.acceleration.kind=none,aitken,iqn-ils \
  --vary run.window_size=$DT --with run.end_time=$END_IMPL \
  --vary participants.solid.settings.young_modulus=$E \
  --set coupling.on_max_iterations=continue --set coupling.max_iterations=100

"$fsi" sweep "$case_file" --jobs "$jobs" --out "$sweeps/explicit" \
  --vary run.window_size=$DT --with run.end_time=$END_EXPL \
  --vary participants.solid.settings.young_modulus=$E \
  --set coupling.scheme=serial-explicit --set coupling.max_iterations=1 \
  --set participants.fluid.settings.inlet_velocity_amplitude=0 \
  --set participants.fluid.settings.initial_pressure=100

"$fsi" chart stability "$sweeps/explicit" "$sweeps/implicit" \
  --x run.window_size --y participants.solid.settings.young_modulus \
  --panel method --boundary tube --out "$here/stability_map.png"

# The sweep folders' own pages (results tables, outcome charts; not committed).
"$fsi" report "$sweeps/implicit" >/dev/null
"$fsi" report "$sweeps/explicit" >/dev/null
