#!/usr/bin/env bash
# The sanitizer jobs of README command (2); each is a build of its own.
#   address: AddressSanitizer + UndefinedBehaviorSanitizer over every test
#            executable of the engine, the CLI and the viewer, minus the long
#            tests in ASAN_SKIP;
#   thread:  ThreadSanitizer over the Session worker and the viewer's run
#            controller and frame loop (the code that shares state across
#            threads).
# Each executable runs once, all its tests in one process: one process per
# test would pay ASan's libtorch start-up (about 3 CPU seconds) 350 times.
# Usage: scripts/sanitizers.sh [address] [thread]   (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
parallel=$(nproc)
supp="$PWD/tests/sanitizers"

# Long under ASan (tens of seconds to minutes each): whole optimization runs,
# CLIP-guided runs, every shared mesh through every remesh operation, the CLI
# mesh corpus (about 100 processes) and the viewer under Xvfb. Their code
# paths run in the shorter tests that stay.
ASAN_SKIP="DensityEnergyInARun.*:Session.TinyClip*:Session.Bf16*:Session.TargetMeshGuidance*"
ASAN_SKIP+=":CompareMeshes.Decimating*:SurfaceContinuation.*:RemeshingUnderClip.*"
ASAN_SKIP+=":Meshes/RemeshProperties.*:AllSharedMeshes.*:OsMesaCrossCheck.*:CliMeshCorpus.*"
ASAN_SKIP+=":CliStylize.Killed*:CliBatch.Killed*:CliBatch.Terminated*:CliAblate.*:ViewerCli.*"
# Memory under ASan is not the program's: its shadow maps terabytes of
# address space (an RLIMIT_AS test cannot run) and its allocator refuses a
# failed allocation by aborting.
ASAN_SKIP+=":MemoryModel.PredictsIterations*:MemoryModel.RoomReads*:SessionMemory.*:CliMemory.*"
# The Session worker tests (start, pause, step, stop, restart, live changes)
# and the viewer's run controller and frame loop.
TSAN_ONLY="Session.Worker*:Session.StartsAgain*:Session.LiveEdits*:Session.Snapshots*:FrameLoop.*:Actions.*"

configure() {  # build-dir sanitizers
  cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
        -DR3M_SANITIZE="$2" -DR3M_BUILD_BENCHMARKS=OFF -DR3M_WERROR=ON -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=16 \
        -DCMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_MODE=PRE_TEST  # no test run at build time
}

# Runs each executable (in its build folder, as ctest does) with the gtest
# filter, $parallel at a time; prints the log of each that fails.
run_executables() {  # filter executable...
  local filter=$1 failed=0 logs
  shift
  logs=$(mktemp -d)
  for exe in "$@"; do
    while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || failed=1; done
    (cd "$(dirname "$exe")" && "./$(basename "$exe")" --gtest_brief=1 --gtest_filter="$filter" \
       > "$logs/$(basename "$exe").log" 2>&1 \
       && echo "sanitizers: $(basename "$exe") passed" \
       || { echo "sanitizers: $(basename "$exe") FAILED"; cat "$logs/$(basename "$exe").log"; exit 1; }) &
  done
  while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || failed=1; done
  rm -rf "$logs"
  return $failed
}

address() {
  configure build-asan address,undefined
  cmake --build build-asan -j"$parallel"
  mapfile -t exes < <(find build-asan/tests -name 'r3m_*test*' -type f -executable | sort)
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS="suppressions=$supp/lsan.supp" \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    run_executables "-$ASAN_SKIP" "${exes[@]}"
}

thread() {
  configure build-tsan thread
  cmake --build build-tsan -j"$parallel" --target r3m_stylize_tests r3m_viewer_app_tests
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp" \
    run_executables "$TSAN_ONLY" build-tsan/tests/stylize/r3m_stylize_tests build-tsan/tests/viewer/r3m_viewer_app_tests
}

[ $# -gt 0 ] || set -- address thread
for job in "$@"; do "$job"; done
