#!/bin/sh
# The spring-mounted cylinder of tests/fluid_participant/case_cylinder.toml (R = 0.1 m, closed
# 1.6 m box, rho = 1, nu = 1e-3, k = 3 N/m^2, released from x0 = 0.01 m) coupled to
# partita-fluid2d through `fsi run`: explicit coupling at several mass ratios m / (rho pi R^2)
# (amplification of the alternating mode, median ratio of second differences of the velocity over
# windows 28-35; stable or not), IQN-ILS and Aitken at m = m_a0, and the frequency on several
# grids (BENCHMARKS.md, "Coupled fluid: added mass"). Usage: bench/fluid_added_mass.sh BUILD_DIR
set -e
build=${1:?usage: $0 BUILD_DIR}
here=$(cd "$(dirname "$0")/.." && pwd)
case_file=$here/tests/fluid_participant/case_cylinder.toml
out=${TMPDIR:-/tmp}/fluid_added_mass.$$
mkdir -p "$out"
ma0=0.031415926535897934
# The fluid body starts where the body does (x0): rigid_body.py writes the displacement x - x0.
body='participants.fluid.settings.body=[{shape="circle",center=[0.01,0.0],radius=0.1,coupling="velocity",forcing_iterations=0}]'
run() {  # name, then --set arguments
  name=$1; shift
  if nice "$build/bin/fsi" run "$case_file" --quiet --run-dir "$out/$name" \
      --set 'participants.body.settings.mode="spring"' --set "$body" "$@" > "$out/$name.log" 2>&1
  then echo "$name: completed"; else echo "$name: FAILED ($(grep -m1 -o 'failed.*\|diverged.*' "$out/$name.log" | cut -c1-160))"; fi
}
analyse() {  # run folder, mass
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
run, m = sys.argv[1], float(sys.argv[2])
f = h5py.File(run + "/interface.h5", "r")
t = f["/time"][:].ravel(); v = f["/fields/velocity"][:, 0]
d = f["/fields/displacement"][:, 0] + 0.01  # x = x0 + the displacement written
b = v[2:] - 2 * v[1:-1] + v[:-2]
r = b[1:] / b[:-1]
lam = np.median(r[27:34]) if len(r) > 34 else float("nan")
z = [t[i-1] + (t[i]-t[i-1]) * d[i-1] / (d[i-1]-d[i]) for i in range(1, len(d)) if d[i-1] * d[i] < 0 or (d[i-1] != 0 and d[i] == 0)]
om = 2*np.pi*(len(z)-2)/sum(z[i+2]-z[i] for i in range(len(z)-2)) if len(z) >= 3 else float("nan")
ca = (3.0/om**2 - m)/(np.pi*0.01) if om == om else float("nan")
print("  windows %d, max|x| %.4g m, amplification %.3f, omega %.4f rad/s, C_a (undamped) %.4f" % (len(d), abs(d).max(), lam, om, ca))
PY
}
for r in 0.5 1.0 1.2 1.4 1.6 2.0; do
  m=$(/usr/bin/python3 -c "print($r*$ma0)")
  run "explicit_$r" --set run.end_time=0.6 --set "participants.body.settings.mass=$m" --set 'participants.fluid.settings.grid.cells=[128,128]'
  analyse "$out/explicit_$r" "$m" || true
done
for acc in iqn-ils aitken; do
  run "implicit_$acc" --set run.end_time=0.6 --set "participants.body.settings.mass=$ma0" \
    --set 'participants.fluid.settings.grid.cells=[128,128]' --set 'coupling.scheme="serial-implicit"' \
    --set coupling.max_iterations=60 \
    --set 'coupling.convergence=[{field="force",kind="relative",limit=1e-6},{field="velocity",kind="relative",limit=1e-6}]' \
    --set "coupling.acceleration={kind=\"$acc\",initial_relaxation=0.1}"
  awk -F, 'NR>1{s+=$3;n++}END{printf "  %.2f iterations per window over %d windows\n", s/n, n}' "$out/implicit_$acc/coupling.csv"
done
m2=$(/usr/bin/python3 -c "print(2*$ma0)")
for n in 128 192 256 512; do
  run "frequency_$n" --set run.end_time=2.6 --set "participants.body.settings.mass=$m2" --set "participants.fluid.settings.grid.cells=[$n,$n]"
  analyse "$out/frequency_$n" "$m2" || true
done
# Refinement at fixed nu dt / h^2 with implicit coupling (BENCHMARKS.md; 2-5 min each): REFINE=1.
if [ "${REFINE:-0}" = 1 ]; then
  for cfg in "128 1" "192 2" "256 4"; do
    set -- $cfg
    run "implicit_refined_$1" --set run.end_time=2.6 --set "participants.body.settings.mass=$m2" \
      --set "participants.fluid.settings.grid.cells=[$1,$1]" --set "participants.fluid.settings.participant.substeps=$2" \
      --set 'coupling.scheme="serial-implicit"' --set coupling.max_iterations=60 \
      --set 'coupling.convergence=[{field="force",kind="relative",limit=1e-6},{field="velocity",kind="relative",limit=1e-6}]' \
      --set 'coupling.acceleration={kind="iqn-ils",initial_relaxation=0.1}'
    analyse "$out/implicit_refined_$1" "$m2" || true
  done
fi
echo "runs in $out"
