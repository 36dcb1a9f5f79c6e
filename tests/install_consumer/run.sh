#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, then configures, builds and runs the
# outside C++-only project in this directory against it twice: with
# find_package(piezoflag COMPONENTS structure) (the configure step checks that nothing
# else was loaded or looked for), and with the whole package (CONSUMER_WHOLE_PACKAGE=ON).
# Usage: run.sh BUILD_DIR CXX_COMPILER
set -euo pipefail
build=$1
cxx=$2
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
test -x "$tmp/prefix/bin/piezoflag"
cmakedir=$(dirname "$(ls "$tmp"/prefix/lib*/cmake/piezoflag/piezoflagConfig.cmake)")
for comp in types structure fluid provenance analysis model coupling config io core program; do
  test -f "$cmakedir/piezoflag_${comp}Targets.cmake"
done
test -d "$tmp/prefix/share/piezoflag"
"$tmp/prefix/bin/piezoflag" --version
for mode in structure whole; do
  whole=OFF
  [ "$mode" = whole ] && whole=ON
  echo "--- consumer: $mode"
  cmake -S "$here" -B "$tmp/consumer-$mode" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
    -DCONSUMER_WHOLE_PACKAGE=$whole > "$tmp/configure-$mode.log" 2>&1 ||
    { cat "$tmp/configure-$mode.log"; exit 1; }
  grep -E "^-- Found [A-Za-z0-9_]+:|^-- The [A-Z]+ compiler identification" \
    "$tmp/configure-$mode.log" | sed 's/^/    /' | cut -c1-100
  cmake --build "$tmp/consumer-$mode" > "$tmp/build-$mode.log" 2>&1 ||
    { cat "$tmp/build-$mode.log"; exit 1; }
  "$tmp/consumer-$mode/consumer"
done
