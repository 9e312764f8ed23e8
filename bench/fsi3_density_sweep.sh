#!/usr/bin/env bash
# The added-mass stability of each coupling on the Turek-Hron FSI3 geometry: the solid's density
# from 0.5 to 100 times the fluid's (1000 kg/m^3), for explicit coupling and for serial-implicit
# with Aitken, IQN-ILS and IQN-IMVJ, over the first 0.1 s of the case at D/20 (100 windows of
# 1e-3 s; the added-mass instability of explicit coupling shows within 30 windows, see
# BENCHMARKS.md). Writes the sweep folder (results.csv: outcome and iterations per point) and
# `fsi chart stability` (PNG + CSV) into it. The solid's Newton tolerance is 1e-8 here: at 50 and
# 100 times the fluid's density its residual stalls at 1.1e-10, above the case's 1e-10.
# The shipped chart, cases/turek_hron_fsi3/density_stability.png, is this sweep.
#   bash bench/fsi3_density_sweep.sh [BUILD_DIR] [OUT_DIR]     # about 15-30 min on 2 cores
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
out=${2:-$here/cases/turek_hron_fsi3/sweeps/density}
export HOME=${HOME:-$(mktemp -d)} MPLCONFIGDIR=${MPLCONFIGDIR:-$(mktemp -d)}
"$build/bin/fsi" sweep "$here/cases/turek_hron_fsi3" \
  --vary participants.solid.settings.materials.0.density=500,1000,2000,5000,10000,20000,50000,100000 \
  --vary coupling.scheme=serial-explicit,serial-implicit,serial-implicit,serial-implicit \
  --with coupling.max_iterations=1,50,50,50 \
  --with coupling.acceleration.kind=iqn-ils,aitken,iqn-ils,iqn-imvj \
  --set run.end_time=0.1 --set participants.solid.settings.dynamic.tolerance=1e-8 \
  --jobs "${JOBS:-2}" --out "$out"
"$build/bin/fsi" chart stability "$out" --x participants.solid.settings.materials.0.density \
  --y run.window_size --panel method --boundary none --out "$out/stability.png"
