#!/usr/bin/env bash
# Turek-Hron CSM1 (static, SVK, plane strain, gravity (0,-2)): partita-solid side by side with
# CalculiX (ccx 2.20, Debian package calculix-ccx) on the same gmsh meshes of
# cases/turek_hron_csm1/flag.geo (structured, clamped along the cylinder arc in both codes).
# Whole-process wall time (GNU time), median of RUNS runs, and the tip displacement of point A
# against the reference. Prints a Markdown table.
#
#   bash bench/csm1_vs_calculix.sh [build folder]
#   RUNS=5 SIZES="0.01 0.005 0.0025" bash bench/csm1_vs_calculix.sh
#
# Rows per mesh size h (m):
#   partita quad9, case settings, .geo  cases/turek_hron_csm1/case.toml as is (1 load step,
#                                  watchdog line search), only mesh.size changed, no fields.h5;
#                                  partita-solid meshes the .geo itself (gmsh loaded, timed)
#   partita quad9, case settings, .msh  the same from a .msh gmsh wrote beforehand (not timed,
#                                  like CalculiX's deck): read without gmsh
#   partita quad8, .msh            second_order = "incomplete": the node set of CPE8
#   ccx CPE8                       CalculiX defaults (*STATIC 1., 1.: automatic increments,
#                                  default Newton controls)
#   ccx CPE8, tight                *CONTROLS residual/correction 1e-9 (converged to round-off,
#                                  like partita's 1e-10)
# CalculiX's mesh is written by gmsh outside the timed run (the deck is ready to read); so is
# partita's in the .msh rows. Both run with OMP_NUM_THREADS=1
# (ccx uses 1 thread by default; CHOLMOD would otherwise take both shared cores) under nice.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
solid=$build/bin/partita-solid
runs=${RUNS:-5}
sizes=${SIZES:-0.01 0.005 0.0025}
case_dir=$here/cases/turek_hron_csm1
for tool in ccx gmsh /usr/bin/time python3; do
  command -v "$tool" >/dev/null || { echo "csm1_vs_calculix: $tool not found (tools/debian-packages.txt: calculix-ccx, gmsh, time)" >&2; exit 1; }
done
[ -x "$solid" ] || { echo "csm1_vs_calculix: $solid not built (cmake --build build --target partita-solid)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_NUM_THREADS=1
timed() {  # times-file, command...: append "wall user sys maxrss" of one run
  local tf=$1; shift
  nice /usr/bin/time -a -o "$tf" -f '%e %U %S %M' "$@"
}

partita_row() {  # label, h, load_steps, line_search, second_order, mesh (geo | msh)
  local label=$1 h=$2 steps=$3 ls=$4 so=$5 mesh=${6:-geo}
  local d=$out/p-$RANDOM$RANDOM
  mkdir -p "$d"
  cp "$case_dir/flag.geo" "$d/"
  if [ "$mesh" = msh ]; then
    local inc=0
    [ "$so" = incomplete ] && inc=1
    (cd "$d" && gmsh -2 -order 2 -setnumber Mesh.RecombineAll 1 \
       -setnumber Mesh.SecondOrderIncomplete $inc -setnumber Mesh.MeshSizeMax "$h" \
       -setnumber Mesh.MeshSizeMin "$(python3 -c "print(0.5 * $h)")" -setnumber h "$h" \
       -format msh41 -o flag.msh flag.geo >gmsh.log 2>&1)
  fi
  sed -e "s/^size = .*/size = $h/" -e '/^fields = /d' -e "s/^file = .*/file = \"flag.$mesh\"/" \
      -e "s/^load_steps = .*/load_steps = $steps/" -e "s/^line_search = .*/line_search = \"$ls\"/" \
      -e "s/^second_order = .*/second_order = \"$so\"/" "$case_dir/case.toml" >"$d/case.toml"
  for ((i = 1; i <= runs; ++i)); do
    if ! timed "$d/times" "$solid" "$d/case.toml" --output "$d/run$i" >"$d/log" 2>&1; then
      echo "| $label | $h | failed: $(tail -1 "$d/log" | cut -c1-150) |"; return
    fi
  done
  local elements dofs iters last
  elements=$(sed -n 's/^partita-solid: \([0-9]*\) elements.*/\1/p' "$d/log")
  dofs=$(sed -n 's/.* \([0-9]*\) free DOFs/\1/p' "$d/log")
  iters=$(awk -F, 'NR > 1 { n += $3 } END { print n }' "$d/run1/points.csv")
  last=$(tail -1 "$d/run1/points.csv")
  python3 "$here/bench/fem/row.py" "$label" "$h" "$elements" "$dofs" "$iters" \
    "$(cut -d, -f4 <<<"$last")" "$(cut -d, -f5 <<<"$last")" "$d/times"
}

ccx_row() {  # label, h, extra gmsh_to_ccx.py arguments...
  local label=$1 h=$2; shift 2
  local d=$out/c-$RANDOM$RANDOM
  mkdir -p "$d"
  cp "$case_dir/flag.geo" "$d/"
  (cd "$d" && gmsh -2 -order 2 -setnumber Mesh.SecondOrderIncomplete 1 \
     -setnumber Mesh.SaveGroupsOfNodes 1 -setnumber Mesh.MeshSizeMax "$h" \
     -setnumber h "$h" -format inp -o mesh.inp flag.geo >gmsh.log 2>&1 &&
   python3 "$here/bench/fem/gmsh_to_ccx.py" mesh.inp csm1.inp "$@" >/dev/null)
  for ((i = 1; i <= runs; ++i)); do
    rm -f "$d/csm1.dat"
    if ! (cd "$d" && timed times ccx -i csm1 >log 2>&1) || ! grep -q '^ *[0-9]' "$d/csm1.dat"; then
      echo "| $label | $h | failed: $(grep -i error "$d/log" | head -1 | cut -c1-150) |"; return
    fi
  done
  local elements dofs iters incs a
  elements=$(grep -c '^[0-9]' <(sed -n '/^\*ELEMENT/,/^\*/p' "$d/csm1.inp"))
  dofs=$(awk '/number of equations/ { getline; print $1; exit }' "$d/log")
  iters=$(grep -c '^ iteration' "$d/log")
  incs=$(grep -c '^ increment [0-9]* attempt' "$d/log")
  a=$(awk '/displacements/ { getline; getline; print $2, $3; exit }' "$d/csm1.dat")
  python3 "$here/bench/fem/row.py" "$label" "$h" "$elements" "$dofs" "$iters ($incs incr.)" \
    "${a% *}" "${a#* }" "$d/times"
}

echo "CSM1, $runs runs per row, $(nproc --all) cores, load average at start: $(cut -d' ' -f1-3 /proc/loadavg); $(ccx -v 2>&1 | grep -o 'Version [0-9.]*' | head -1 || true)"
echo
echo "| code, element, settings | h (m) | elements | DOFs | Newton iterations | ux_A (e-3 m) | err | uy_A (e-3 m) | err | wall s, median (min-max) | CPU s (user+sys), median | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for h in $sizes; do
  partita_row "partita quad9, case settings (1 step, line search), .geo" "$h" 1 backtracking complete geo
  partita_row "partita quad9, case settings, .msh" "$h" 1 backtracking complete msh
  partita_row "partita quad8, case settings, .msh" "$h" 1 backtracking incomplete msh
  ccx_row "ccx CPE8, default controls" "$h"
  ccx_row "ccx CPE8, tight controls" "$h" --tight
done
echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
