#!/usr/bin/env bash
# README command (2): install dependencies, build everything, run every test,
# build the .deb and run its binaries from an unpacked copy, then the
# sanitizer jobs (scripts/sanitizers.sh: ASan + UBSan over the engine, CLI and
# viewer tests; TSan over the threaded code) and the fuzzers (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

./scripts/install-deps.sh

# Unity sources (16 .cpp per compiler run) parse libtorch's headers once per
# batch instead of once per file: about half the build's CPU time.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DR3M_WERROR=ON -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=16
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

./scripts/sanitizers.sh address thread

# Fuzzing: all eight harnesses, 20 s each (about 24 s with start-up). The
# five over the weight, checkpoint, pickle, safetensors and config readers
# need a clang build of the engine: about 5 minutes cold on 2 cores.
FUZZ_SECONDS=${FUZZ_SECONDS:-20} ./scripts/fuzz.sh
