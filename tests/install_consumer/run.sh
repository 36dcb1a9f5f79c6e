#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, then configures, builds and runs the
# outside project in this directory against it (find_package(piezoflag), piezoflag::structure).
# Usage: run.sh BUILD_DIR CXX_COMPILER
set -euo pipefail
build=$1
cxx=$2
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
test -x "$tmp/prefix/bin/piezoflag"
test -f "$tmp/prefix/lib/cmake/piezoflag/piezoflagConfig.cmake" ||
  test -f "$tmp"/prefix/lib*/cmake/piezoflag/piezoflagConfig.cmake
test -d "$tmp/prefix/share/piezoflag"
"$tmp/prefix/bin/piezoflag" --version
cmake -S "$here" -B "$tmp/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" ||
  { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer"
