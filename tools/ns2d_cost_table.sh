#!/usr/bin/env bash
# Cost of partita-fluid2d per time step against the number of cells (issue 4): the CFD1 case
# on uniform grids from 10k to 2M cells, 40 steps each, one run at a time. Prints one row per
# grid from each run's summary.toml: wall per step (the steps alone), pressure share,
# factorizations (pressure + Helmholtz), CPU of the whole run and peak memory. Run it on a quiet machine; the load average before
# and after is printed with the table.
#   bash tools/ns2d_cost_table.sh [BUILD_DIR] [CASE]      (defaults: build, CFD1's case.toml)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
case=${2:-$root/cases/turek_hron_cfd1/case.toml}
out=$(mktemp -d)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); case $case; $(date -u +%FT%TZ)"
echo "| cells | grid | steps | wall per step | pressure share | factorizations (s) | CPU of the run (s) | peak memory |"
echo "|---|---|---|---|---|---|---|---|"
# dt at CFL 0.6 on a uniform grid is about 0.0098 s x (250 / nx) for CFD1: 40 steps.
for grid in 250x41 500x82 1000x164 2000x328 3500x574; do
  nx=${grid%x*}
  end=$(/usr/bin/python3 -c "print(40 * 0.0098 * 250 / $nx)")
  "$build/bin/partita-fluid2d" "$case" --cells "$grid" --end "$end" --quiet --output "$out/$grid" > /dev/null
  /usr/bin/python3 - "$out/$grid/summary.toml" "$grid" <<'PY'
import sys, tomllib
s = tomllib.load(open(sys.argv[1], "rb"))
n = s["cells"][0] * s["cells"][1]
steps = s["steps"]
print(f"| {n/1e3:.0f}k | {sys.argv[2]} | {steps} | {1e3*s['seconds_per_step']:.1f} ms | "
      f"{100*s['pressure_share']:.0f} % | {s['factorize_seconds']:.2f} | {s['cpu_seconds']:.1f} | "
      f"{s['peak_memory_mb']:.0f} MB |")
PY
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$out"
