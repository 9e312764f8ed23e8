#!/usr/bin/env bash
# Soak: the tube with IQN-ILS over many windows (default 100,000), sampling each process's
# resident memory and open file descriptors, then the run folder's size. A benchmark, not a
# test: it takes minutes.
#   bash bench/soak.sh [windows] [output_interval]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
fsi=${PARTITA_BUILD:-$here/build}/bin/fsi
windows=${1:-100000}
interval=${2:-1000}
out=$(mktemp -d /tmp/partita-soak-XXXXXX)
end=$(/usr/bin/python3 -c "print($windows * 0.01)")
"$fsi" run "$here/cases/elastic_tube_1d" --quiet --run-dir "$out/run" \
  --set run.end_time="$end" --set run.output_interval="$interval" > "$out/fsi.log" 2>&1 &
fsi_pid=$!
sample() {  # name pid -> "rss_kB fds"
  local pid=$1
  echo "$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || echo -) $(ls /proc/$pid/fd 2>/dev/null | wc -l)"
}
pids_of() {  # every process whose working folder is the run folder: coupler and participants
  for d in /proc/[0-9]*; do
    [ "$(readlink "$d/cwd" 2>/dev/null)" = "$out/run" ] || continue
    echo "${d#/proc/} $(basename "$(tr '\0' ' ' < "$d/cmdline" | awk '{print $1}')")"
  done
}
sleep 3
echo "| time s | windows done | process | RSS kB | open fds |"
echo "|---|---|---|---|---|"
t0=$(date +%s)
first=1
while kill -0 $fsi_pid 2>/dev/null; do
  done_windows=$(($(wc -l < "$out/run/coupling.csv" 2>/dev/null || echo 1) - 1))
  while read -r pid name; do
    [ -z "$pid" ] && continue
    read -r rss fds <<< "$(sample "$pid")"
    echo "| $(( $(date +%s) - t0 )) | $done_windows | $name | $rss | $fds |"
  done <<< "$(pids_of)"
  [ $first = 1 ] && first=0
  sleep 30
done
wait $fsi_pid || { echo "soak run failed:"; tail -5 "$out/fsi.log"; exit 1; }
echo
echo "windows: $windows, output_interval: $interval"
/usr/bin/python3 - "$out/run" <<'PY'
import json, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
print(f"status {s['status']}, mean iterations {s['mean_iterations']}, "
      f"windows not converged {s['windows_not_converged']}, loop {s['loop_seconds']:.1f} s")
for f in sorted(os.listdir(d)):
    print(f"  {f}: {os.path.getsize(os.path.join(d, f))} bytes")
PY
du -sb "$out/run"
rm -rf "$out"
