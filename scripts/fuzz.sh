#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz with clang (ASan + UBSan) in
# build-fuzz and runs each for FUZZ_SECONDS (default 30) on a scratch copy of
# its seed corpus, one at a time. Exits non-zero when any harness finds a
# crash, a broken contract, a hang (> 2 s on one input) or an out-of-memory
# (> 1 GiB); the input is kept under build-fuzz/fuzz-artifacts/<target>/.
# Prints one line per target: executions, seconds, result.
#
#   FUZZ_SECONDS=60 scripts/fuzz.sh                 # every target, 60 s each
#   FUZZ_TARGETS="pickle config" scripts/fuzz.sh    # a subset
#   FUZZ_BUILD_JOBS=1 scripts/fuzz.sh               # compile jobs (default: all cores)
#
# Reproduce a finding: build-fuzz/tests/fuzz/r3m_fuzz_<target> <artifact file>.
# Needs scripts/install-deps.sh (clang, libclang-rt-14-dev for libFuzzer).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${FUZZ_SECONDS:-30}
jobs=${FUZZ_BUILD_JOBS:-$(nproc)}
targets=${FUZZ_TARGETS:-"mesh zip tokenizer pickle weights safetensors checkpoint config"}

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DR3M_BUILD_FUZZERS=ON \
      -DR3M_BUILD_TESTS=OFF -DR3M_BUILD_APP=OFF -DR3M_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
build_targets=()
for t in $targets; do build_targets+=("r3m_fuzz_$t"); done
cmake --build build-fuzz -j"$jobs" --target "${build_targets[@]}"

# Scratch corpora and the harnesses' scratch files in memory when possible.
shm=/tmp
[ -d /dev/shm ] && [ -w /dev/shm ] && shm=/dev/shm
scratch=$(mktemp -d -p "$shm" r3m-fuzz.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
export TMPDIR="$scratch"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=0:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# Seeds, plus every input a fuzzer once failed on (tests/data/fuzz_regressions).
seeds_of() {
  case "$1" in
    mesh) echo tests/data/mesh_malformed tests/data/mesh_wellformed ;;
    *) echo "tests/data/fuzz_seeds/$1" ;;
  esac
  [ -d "tests/data/fuzz_regressions/$1" ] && echo "tests/data/fuzz_regressions/$1"
  return 0
}

failed=0
summary=()
for t in $targets; do
  corpus="$scratch/corpus-$t"
  artifacts="build-fuzz/fuzz-artifacts/$t"
  log="build-fuzz/fuzz-artifacts/$t.log"
  mkdir -p "$corpus" "$artifacts"
  for dir in $(seeds_of "$t"); do
    find "$dir" -maxdepth 1 -type f ! -name '*.tsv' ! -name '*.md' -exec cp {} "$corpus/" \;
  done
  start=$(date +%s)
  set +e
  "build-fuzz/tests/fuzz/r3m_fuzz_$t" -max_total_time="$seconds" -timeout=2 -rss_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" >"$log" 2>&1
  rc=$?
  set -e
  elapsed=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [ "$rc" -eq 0 ]; then
    result=ok
  else
    failed=1
    if grep -q "ERROR: libFuzzer: timeout" "$log"; then result="HANG"
    elif grep -q "ERROR: libFuzzer: out-of-memory\|malloc(.*) exceeds limit" "$log"; then result="OOM"
    else result="CRASH"; fi
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    result="$result (rc $rc) ${artifact:-see $log}"
    tail -40 "$log" >&2
  fi
  summary+=("$(printf 'fuzz %-12s %10s execs %5ss  %s' "$t" "${execs:-?}" "$elapsed" "$result")")
  echo "${summary[-1]}"
done

echo "---- fuzz summary (${seconds}s per target) ----"
printf '%s\n' "${summary[@]}"
exit "$failed"
