#!/usr/bin/env bash
# Installs piezoflag's Debian 12 dependencies (as root) and builds it in Release into
# ./build. Safe to re-run: apt skips what is installed, cmake rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake
  libsundials-dev libsuitesparse-dev liblapack-dev libeigen3-dev libhdf5-dev
  doctest-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libfftw3-dev libnlopt-dev libopenmpi-dev openmpi-bin pkg-config
  python3-numpy python3-matplotlib python3-h5py python3-pandas hdf5-tools
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# `import piezoflag` for Debian's /usr/bin/python3: a .pth file naming this clone's python/
# (rewritten each time, so it follows the clone that last ran this script).
pth=/usr/lib/python3/dist-packages/piezoflag.pth
if [ -d "$(dirname "$pth")" ] && [ -w "$(dirname "$pth")" ]; then
  printf '%s\n' "$PWD/python" >"$pth"
else
  echo "note: cannot write $pth; use PYTHONPATH=$PWD/python for import piezoflag" >&2
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
