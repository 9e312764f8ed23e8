#!/bin/bash
# The participant library as others get it: configure this tree with FSI_INTERFACES_ONLY (the
# four other dependencies switched off, so the build must not need them), build, install into a
# temporary prefix, then build a project outside the tree against it twice, with
# find_package(Partita) (tests/install/external) and with pkg-config, and run both.
#   test_external_project.sh SOURCE_DIR VERSION [COMPILER_LAUNCHER]
# Fails (exit 1) naming the step that went wrong.
set -euo pipefail
src=$1 version=$2 launcher=${3:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/partita-install-XXXXXX")
trap 'rm -rf "$work"' EXIT
step() { echo "== $*"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

step "configure the participant library alone"
cmake -S "$src" -B "$work/build" -DFSI_INTERFACES_ONLY=ON -DCMAKE_BUILD_TYPE=Release \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher -DCMAKE_C_COMPILER_LAUNCHER=$launcher} \
  -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON -DCMAKE_DISABLE_FIND_PACKAGE_SUNDIALS=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_HDF5=ON -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON \
  > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure"; }
step "build and install into a temporary prefix"
cmake --build "$work/build" -j2 > "$work/build.log" 2>&1 || { tail -40 "$work/build.log"; fail "build"; }
cmake --install "$work/build" --prefix "$work/prefix" > "$work/install.log" 2>&1 ||
  { cat "$work/install.log"; fail "install"; }
# The installed tree is relocatable and self-contained: move it, and no file of the package
# may name the source or the build tree.
mv "$work/prefix" "$work/moved"
prefix=$work/moved
test -f "$prefix/include/partita/interfaces/participant.hpp" || fail "participant.hpp not installed"
test -f "$prefix/include/partita/common/version.hpp" || fail "version.hpp not installed"
test ! -e "$prefix/include/coupler" || fail "the coupler's headers were installed"
test ! -e "$prefix/bin" || fail "FSI_INTERFACES_ONLY installed programs: $(ls "$prefix/bin")"
cfgdir=$(dirname "$(find "$prefix" -name PartitaConfig.cmake)")
test -f "$cfgdir/PartitaConfigVersion.cmake" || fail "no PartitaConfigVersion.cmake"
pc=$(find "$prefix" -name partita.pc)
test -n "$pc" || fail "no partita.pc"
if grep -l -e "$src" -e "$work/build" "$cfgdir"/*.cmake "$pc"; then
  fail "the installed package names the source or build tree (files above)"
fi

step "find_package(Partita $version) in an external project"
cmake -S "$src/tests/install/external" -B "$work/ext" -DCMAKE_PREFIX_PATH="$prefix" \
  -DPARTITA_REQUEST="$version" > "$work/ext.log" 2>&1 || { cat "$work/ext.log"; fail "external configure"; }
cmake --build "$work/ext" > "$work/ext-build.log" 2>&1 || { cat "$work/ext-build.log"; fail "external build"; }
out=$("$work/ext/my_solver") || fail "my_solver (find_package build) exited with $?"
echo "$out"
[[ $out == "partita $version (revision "*"): participant \`solid\` ready" ]] ||
  fail "my_solver printed '$out'; expected the version $version"

step "a request for another major version is refused by the version file"
if cmake -S "$src/tests/install/external" -B "$work/ext9" -DCMAKE_PREFIX_PATH="$prefix" \
     -DPARTITA_REQUEST=9.0 > "$work/ext9.log" 2>&1; then
  fail "find_package(Partita 9.0) accepted version $version"
fi
grep -q "compatible with requested version \"9.0\"" "$work/ext9.log" || { cat "$work/ext9.log"; fail "refused for another reason"; }

step "pkg-config --cflags --libs partita"
export PKG_CONFIG_PATH=$(dirname "$pc")
[[ $(pkg-config --modversion partita) == "$version" ]] || fail "pkg-config --modversion: $(pkg-config --modversion partita)"
# shellcheck disable=SC2046  # the flags are words
c++ -std=c++20 "$src/tests/install/external/my_solver.cpp" -o "$work/my_solver_pc" \
  $(pkg-config --cflags --libs partita) || fail "compiling with pkg-config's flags"
out=$("$work/my_solver_pc") || fail "my_solver (pkg-config build) exited with $?"
echo "$out"
[[ $out == "partita $version "* ]] || fail "my_solver_pc printed '$out'"
echo "PASS"
