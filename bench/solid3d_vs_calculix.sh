#!/usr/bin/env bash
# 3D hexahedra and the split hyperelastic laws: partita-solid side by side with CalculiX
# (ccx 2.20, Debian package calculix-ccx) on the same gmsh meshes of 20-node hexahedra
# (C3D20: hex20 with second_order = "incomplete", full 27-point integration in both codes).
# Whole-process wall time and peak RSS (GNU time), median of RUNS runs; the answer of each row
# against CalculiX with tight controls. Prints a Markdown table.
#
#   bash bench/solid3d_vs_calculix.sh [build folder]
#   RUNS=3 CUBE_SIZES="0.25 0.125 0.1" BEAM_SIZES="0.025 0.0166667" bash bench/solid3d_vs_calculix.sh
#
# Cases (both meshes written by gmsh as MSH 2.2 beforehand, not timed; partita-solid reads them
# without gmsh):
#   cube  bench/fem/hexcube.geo/.toml: the unit cube between bonded platens, 20 % compression in
#         8 load steps (ccx: *STATIC 0.25, 1., automatic increments with cutback), split neo-Hookean (C10 = 0.4 MPa) and split
#         Mooney-Rivlin (C10 = 0.3, C01 = 0.1 MPa), D1 = 2e-7 1/Pa; the answer is the total
#         reaction F_z on `top` (partita: reactions.csv; ccx: *NODE PRINT, TOTALS=ONLY, RF).
#   beam  cases/cantilever_3d/case_hex.toml (beam_hex.geo, SVK, NLGEOM, shear traction on the
#         tip as consistent nodal forces in ccx): the answer is u_y at A = (1, 0.05, 0.05).
# partita's row names the linear solver that finished the run (automatic: CHOLMOD, or UMFPACK for
# the rest of the run once a tangent was not positive definite).
# ccx rows: CalculiX's default Newton controls, and *CONTROLS residual/correction 1e-9
# ("tight", converged like partita's 1e-10). OMP_NUM_THREADS=1 (ccx's default; CHOLMOD would
# otherwise take both shared cores), under nice.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
solid=$build/bin/partita-solid
runs=${RUNS:-3}
cube_sizes=${CUBE_SIZES:-0.25 0.125 0.1}
beam_sizes=${BEAM_SIZES:-0.025 0.0166667}
for tool in ccx gmsh /usr/bin/time python3; do
  command -v "$tool" >/dev/null || { echo "solid3d_vs_calculix: $tool not found (tools/debian-packages.txt: calculix-ccx, gmsh, time)" >&2; exit 1; }
done
[ -x "$solid" ] || { echo "solid3d_vs_calculix: $solid not built (cmake --build build --target partita-solid)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_NUM_THREADS=1 HOME=$out
timed() {  # times-file, command...: append "wall user sys maxrss" of one run
  local tf=$1; shift
  nice /usr/bin/time -a -o "$tf" -f '%e %U %S %M' "$@"
}
stats() {  # times-file: "wall median (min-max) | CPU median | peak MB"
  python3 - "$1" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
w = [r[0] for r in rows]; c = [r[1] + r[2] for r in rows]
print(f"{statistics.median(w):.2f} ({min(w):.2f}-{max(w):.2f}) | {statistics.median(c):.2f} | {max(r[3] for r in rows) / 1024:.0f}")
PY
}

mesh() {  # dir, geo, h
  (cd "$1" && gmsh -3 -order 2 -setnumber Mesh.SecondOrderIncomplete 1 -setnumber h "$3" \
     -format msh22 -o mesh.msh "$2" >gmsh.log 2>&1)
}

# One case at one size: partita, ccx default, ccx tight; prints three rows.
compare() {  # kind (cube | beam), law (neo-hooke | mooney-rivlin | svk), h
  local kind=$1 law=$2 h=$3 d=$out/$1-$2-$3
  mkdir -p "$d"
  if [ "$kind" = cube ]; then
    mesh "$d" "$here/bench/fem/hexcube.geo" "$h"
    sed -e 's/^file = .*/file = "mesh.msh"/' "$here/bench/fem/hexcube.toml" >"$d/case.toml"
    if [ "$law" = mooney-rivlin ]; then
      sed -i -e 's/^model = .*/model = "mooney-rivlin-split"/' -e 's/^C10 = .*/C10 = 0.3e6\nC01 = 0.1e6/' "$d/case.toml"
    fi
  else
    mesh "$d" "$here/cases/cantilever_3d/beam_hex.geo" "$h"
    sed -e 's/^file = .*/file = "mesh.msh"/' -e 's/^size = .*//' -e '/^fields = /d' \
      "$here/cases/cantilever_3d/case_hex.toml" >"$d/case.toml"
  fi
  local ccxlaw=neo-hooke
  [ "$law" = mooney-rivlin ] && ccxlaw=mooney-rivlin
  if [ "$kind" = beam ]; then
    python3 "$here/bench/fem/hex_to_ccx.py" "$d/mesh.msh" "$d/default.inp" cantilever >/dev/null
    python3 "$here/bench/fem/hex_to_ccx.py" "$d/mesh.msh" "$d/tight.inp" cantilever --tight >/dev/null
  else
    python3 "$here/bench/fem/hex_to_ccx.py" "$d/mesh.msh" "$d/default.inp" cube --law $ccxlaw >/dev/null
    python3 "$here/bench/fem/hex_to_ccx.py" "$d/mesh.msh" "$d/tight.inp" cube --law $ccxlaw --tight >/dev/null
  fi
  # ccx: the last total force (cube) or U of A (beam) in the .dat.
  local answer_default answer_tight iters_default iters_tight dofs elements
  for deck in default tight; do
    for ((i = 1; i <= runs; ++i)); do
      rm -f "$d/$deck.dat"
      (cd "$d" && timed "$deck.times" ccx -i "$deck" >"$deck.log" 2>&1) ||
        { echo "| $kind $law | $h | ccx $deck failed: $(grep -i error "$d/$deck.log" | head -1 | cut -c1-120) |"; return; }
    done
  done
  ccx_answer() {
    if [ "$kind" = cube ]; then
      awk '/total force/ { getline; getline; v = $3 } END { print v }' "$d/$1.dat"
    else
      awk '/displacements/ { getline; getline; v = $3 } END { print v }' "$d/$1.dat"
    fi
  }
  answer_default=$(ccx_answer default)
  answer_tight=$(ccx_answer tight)
  iters_default=$(grep -c '^ iteration' "$d/default.log" || true)
  iters_tight=$(grep -c '^ iteration' "$d/tight.log" || true)
  dofs=$(awk '/number of equations/ { getline; print $1; exit }' "$d/tight.log")
  for ((i = 1; i <= runs; ++i)); do
    rm -rf "$d/run"
    timed "$d/partita.times" "$solid" "$d/case.toml" --output "$d/run" >"$d/partita.log" 2>&1 ||
      { echo "| $kind $law | $h | partita failed: $(tail -1 "$d/partita.log" | cut -c1-150) |"; return; }
  done
  local answer iters pdofs
  elements=$(sed -n 's/^partita-solid: \([0-9]*\) elements.*/\1/p' "$d/partita.log")
  pdofs=$(sed -n 's/.* \([0-9]*\) free DOFs/\1/p' "$d/partita.log")
  iters=$(awk -F, 'NR > 1 { n += $3 } END { print n }' "$d/run/points.csv")
  if [ "$kind" = cube ]; then
    answer=$(python3 -c "import csv; r = list(csv.DictReader(open('$d/run/reactions.csv'))); print(r[-1]['top_Fz'])")
  else
    answer=$(tail -1 "$d/run/points.csv" | cut -d, -f5)
  fi
  local solver
  solver=$(sed -n 's/^linear solver: \([A-Z]*\).*/\1/p' "$d/partita.log")
  local p_stats c_stats t_stats
  p_stats=$(stats "$d/partita.times"); c_stats=$(stats "$d/default.times"); t_stats=$(stats "$d/tight.times")
  rel() { python3 -c "print(f'{($1) / ($answer_tight) - 1:+.2e}')"; }
  echo "| $kind, $law | $h | $elements | $pdofs ($dofs) | partita hex20 ($solver) | $iters | $answer | $(rel "$answer") | $p_stats |"
  echo "| $kind, $law | $h | $elements | $dofs | ccx C3D20, default | $iters_default | $answer_default | $(rel "$answer_default") | $c_stats |"
  echo "| $kind, $law | $h | $elements | $dofs | ccx C3D20, tight | $iters_tight | $answer_tight | reference | $t_stats |"
}

echo "$runs runs per row, $(nproc --all) cores, load average at start: $(cut -d' ' -f1-3 /proc/loadavg); $(ccx -v 2>&1 | grep -o 'Version [0-9.]*' | head -1 || true)"
echo
echo "| case, law | h (m) | hex20 | DOFs (ccx equations) | code | Newton iterations | answer (N or m) | vs ccx tight | wall s, median (min-max) | CPU s | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for h in $cube_sizes; do
  compare cube neo-hooke "$h"
  compare cube mooney-rivlin "$h"
done
for h in $beam_sizes; do compare beam svk "$h"; done
echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
