#!/usr/bin/env bash
# README command (2): install dependencies, build everything, run every test,
# build the .deb and run its binaries from an unpacked copy, then rebuild the
# mesh/core engine and the CLI with AddressSanitizer + UndefinedBehaviorSanitizer
# and run their tests again.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

./scripts/install-deps.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DR3M_WERROR=ON
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

# The Debian package: built, unpacked into a temporary root (no install, no
# source tree on its paths) and its binaries run from there.
(cd build && cpack -G DEB)
deb=$(ls -t build/textr3mesh_*.deb | head -1)
pkg_root=$(mktemp -d)
dpkg-deb -x "$deb" "$pkg_root"
./tests/install/check_install.sh build "$pkg_root"
rm -rf "$pkg_root"

# The sanitizer build covers the modules whose tests do no libtorch-heavy work.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DR3M_SANITIZE=address,undefined \
      -DR3M_ENGINE_MODULES="core;mesh" -DR3M_BUILD_APP=OFF -DR3M_BUILD_BENCHMARKS=OFF -DR3M_WERROR=ON
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs"
