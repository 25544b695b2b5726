#!/usr/bin/env bash
# Installs the built project under a prefix (default /usr/local):
#   scripts/install.sh [PREFIX]
# bin/textr3mesh, bin/textr3mesh-cli, share/textr3mesh (default config and
# meshes), the desktop entry, icon and man pages. R3M_BUILD_DIR names the
# build folder (default build/). Refuses an unwritable prefix in one line, exit 2.
set -euo pipefail
prefix=$(realpath -m "${1:-/usr/local}")
cd "$(dirname "$0")/.."
build=${R3M_BUILD_DIR:-build}
if [ ! -f "$build/cmake_install.cmake" ]; then
  echo "install: no configured build in '$build'; build first (./scripts/run.sh or cmake --build build)" >&2
  exit 2
fi
root=$prefix
while [ ! -e "$root" ]; do root=$(dirname "$root"); done
if [ ! -d "$root" ] || [ ! -w "$root" ]; then
  echo "install: prefix '$prefix' is not writable ('$root' takes no files); choose another prefix or run as its owner" >&2
  exit 2
fi
cmake --install "$build" --prefix "$prefix"
