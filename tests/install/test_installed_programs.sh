#!/bin/bash
# The programs as installed: `cmake --install` this build into a temporary prefix, move the
# prefix (nothing may depend on where it was installed), and use it outside the source tree:
# every program's --version, a coupled run of a copy of cases/elastic_tube_1d (its summary.json
# names the version and revision --version printed), and `fsi chart run` with the tools found
# beside the installed fsi (PARTITA_TOOLS_DIR unset; an installed fsi never falls back to the
# source tree's tools/).
#   test_installed_programs.sh SOURCE_DIR BUILD_DIR VERSION "PROGRAM;PROGRAM..." (those built)
set -euo pipefail
src=$1 build=$2 version=$3 programs=${4//;/ }
work=$(mktemp -d "${TMPDIR:-/tmp}/partita-installed-XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
unset PARTITA_TOOLS_DIR PARTITA_PYTHON

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" 2>&1 ||
  { cat "$work/install.log"; fail "cmake --install"; }
mv "$work/prefix" "$work/moved"
bin=$work/moved/bin

# fsi's line sets the revision every other program must print.
line=$("$bin/fsi" --version) || fail "fsi --version exited with $?"
echo "$line"
[[ $line =~ ^fsi\ ${version//./\\.}\ \(revision\ ([^\)]+)\)$ ]] || fail "fsi --version printed '$line'"
revision=${BASH_REMATCH[1]}
for p in $programs; do
  [[ -x $bin/$p ]] || fail "$p was not installed"
  got=$("$bin/$p" --version) || fail "$p --version exited with $?"
  [[ $got == "$p $version (revision $revision)" ]] || fail "$p --version printed '$got'"
done

mkdir "$work/case"
cp "$src/cases/elastic_tube_1d/case.toml" "$work/case/"
cd "$work"
"$bin/fsi" run case --set run.end_time=0.05 --quiet > "$work/run.log" 2>&1 ||
  { cat "$work/run.log"; fail "fsi run of the copied case"; }
run=$(ls -d "$work"/case/runs/*/)
grep -q '"status": "completed"' "$run/summary.json" || fail "summary.json: $(cat "$run/summary.json")"
grep -q "\"partita_version\": \"$version\"" "$run/summary.json" || fail "no version in summary.json"
grep -qF "\"partita_revision\": \"$revision\"" "$run/summary.json" || fail "no revision $revision in summary.json"

# A Python without numpy cannot chart: PARTITA_PYTHON is used, and its failure reported.
if PARTITA_PYTHON=/nonexistent/python3 "$bin/fsi" chart run "$run" > "$work/nopy.log" 2>&1; then
  fail "fsi chart ran with PARTITA_PYTHON=/nonexistent/python3"
fi
grep -q "/nonexistent/python3" "$work/nopy.log" || fail "PARTITA_PYTHON not named: $(cat "$work/nopy.log")"
if /usr/bin/python3 -c 'import matplotlib, numpy' 2> /dev/null; then
  MPLCONFIGDIR=$work/mpl "$bin/fsi" chart run "$run" > "$work/chart.log" 2>&1 ||
    { cat "$work/chart.log"; fail "fsi chart run"; }
  ls "$run"/charts/*.png > /dev/null || fail "no charts in $run/charts"
else
  echo "(no numpy/matplotlib for /usr/bin/python3: chart step left out)"
fi
echo "PASS: installed programs $version (revision $revision)"
