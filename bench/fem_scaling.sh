#!/usr/bin/env bash
# Scaling of partita-solid: wall time per Newton iteration against the number of unknowns,
# 2D quad9 and 3D tet10 cantilevers under gravity (bench/fem/block2d.toml, block3d.toml: CSM1
# material, SVK, one load step, full Newton steps, CHOLMOD), peak memory from GNU time.
# The share of the sparse direct solver (CHOLMOD analyze + factorize + solve) is measured by
# an LD_PRELOAD wrapper (bench/fem/solve_timer.c) since the program reports only setup and
# solve wall time. Prints a Markdown table.
#
#   bash bench/fem_scaling.sh [build folder]
#   SIZES2D="0.01 0.005" SIZES3D="0.05" LIMIT=180 bash bench/fem_scaling.sh
#
# A point whose run takes longer than LIMIT seconds (default 180) is stopped and the larger
# sizes of that dimension are skipped. OMP_NUM_THREADS=1 (shared machine; one core per run).
# BLAS_DIR=folder puts another libblas.so.3 first (LD_LIBRARY_PATH; OPENBLAS_NUM_THREADS=1),
# e.g. OpenBLAS unpacked without installing it:
#   apt-get download libopenblas0-pthread && dpkg -x libopenblas0-pthread_*.deb /tmp/ob
#   BLAS_DIR=/tmp/ob/usr/lib/x86_64-linux-gnu/openblas-pthread bash bench/fem_scaling.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
solid=$build/bin/partita-solid
limit=${LIMIT:-180}
sizes2d=${SIZES2D:-0.01 0.005 0.0025 0.00125 0.000625}
sizes3d=${SIZES3D:-0.05 0.035 0.025 0.018 0.0125}
[ -x "$solid" ] || { echo "fem_scaling: $solid not built" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "fem_scaling: /usr/bin/time missing (Debian package time)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cc -O2 -shared -fPIC -o "$out/solve_timer.so" "$here/bench/fem/solve_timer.c" -ldl
export OMP_NUM_THREADS=1
if [ -n "${BLAS_DIR:-}" ]; then
  export LD_LIBRARY_PATH=$BLAS_DIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} OPENBLAS_NUM_THREADS=1
fi
blas=$(ldd "$solid" | awk '/libblas.so/ { print $3 }')

point() {  # label, case name, h; returns 1 when the run was stopped (too long) or failed
  local label=$1 name=$2 h=$3
  local d=$out/$name-$h
  mkdir -p "$d"
  cp "$here/bench/fem/$name.geo" "$d/"
  sed -e "s/^size = .*/size = $h/" "$here/bench/fem/$name.toml" >"$d/case.toml"
  local rc=0
  nice /usr/bin/time -o "$d/time" -f '%e %U %S %M' timeout "$limit" \
    env PARTITA_SOLVE_TIMER="$d/timer" LD_PRELOAD="$out/solve_timer.so" \
    "$solid" "$d/case.toml" --output "$d/out" >"$d/log" 2>&1 || rc=$?
  if [ "$rc" != 0 ]; then
    local what="failed (exit $rc): $(grep -v '^\s' "$d/log" | tail -1 | cut -c1-120)"
    [ "$rc" = 124 ] && what="stopped: longer than $limit s ($(head -1 "$d/log" | sed 's/^partita-solid: //'))"
    echo "| $label | $h | $what |||||||||"
    return 1
  fi
  python3 - "$label" "$h" "$d" <<'PY'
import re, sys
label, h, d = sys.argv[1:4]
log = open(f"{d}/log").read()
el, nodes, dofs = re.search(r"(\d+) elements, (\d+) nodes, (\d+) free DOFs", log).groups()
setup, solve = map(float, re.search(r"setup ([\d.e+-]+) s, solve ([\d.e+-]+) s", log).groups())
its = sum(int(l.split(",")[2]) for l in open(f"{d}/out/points.csv").read().split("\n")[1:] if l)
wall, user, sys_, rss = map(float, open(f"{d}/time").read().split()[-4:])
_, ana, fac, sol, nfac = open(f"{d}/timer").read().split()
lin = float(ana) + float(fac) + float(sol)
print(f"| {label} | {h} | {el} | {int(dofs):,} | {its} | {setup:.2f} | {solve:.2f} | "
      f"{solve / its:.3f} | {lin / solve * 100:.0f} % ({float(fac) / int(nfac):.3f} s per factorization) | "
      f"{wall:.1f} | {user + sys_:.1f} | {rss / 1024:.0f} |")
PY
}

echo "partita-solid scaling, $(nproc --all) cores (OMP_NUM_THREADS=1), load average at start: $(cut -d' ' -f1-3 /proc/loadavg), per-point limit $limit s, BLAS $(readlink -f "$blas")"
echo
echo "| case | h (m) | elements | unknowns | Newton iterations | setup s (mesh + model) | solve s | wall per iteration s | linear solver share of solve | wall s (process) | CPU s | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for h in $sizes2d; do point "2D quad9 cantilever" block2d "$h" || break; done
for h in $sizes3d; do point "3D tet10 cantilever" block3d "$h" || break; done
echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
