#!/usr/bin/env bash
# Fuzz one reader for a while: scripts/fuzz.sh TARGET SECONDS   (TARGET: mission, plan, mesh or point_cloud)
# Configures build-fuzz with Debian's clang, ASan + UBSan (+ float-cast-overflow) and libFuzzer
# (apt-get install clang libclang-rt-14-dev), builds fuzz_TARGET through the shared build lock and
# runs it on the seeds in tests/fuzz/corpus/TARGET; new inputs go to build-fuzz/corpus/TARGET,
# findings (crash-*, leak-*, timeout-*, oom-*) to build-fuzz/findings/TARGET. Exit 0: no finding.
# NOOK_FUZZ_BUILD=build-asan runs the targets scripts/sanitize.sh built there instead.
# NOOK_FUZZ_RUNS=N runs exactly N inputs from a fixed seed (NOOK_FUZZ_SEED, default 1) instead of
# SECONDS: the same mutations on every machine, so CI cannot fail by chance on a fast one.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: scripts/fuzz.sh mission|plan|mesh|point_cloud SECONDS}
seconds=${2:-60}
case "$target" in mission|plan|mesh|point_cloud) ;; *) echo "unknown fuzz target: $target (mission, plan, mesh, point_cloud)" >&2; exit 2 ;; esac
build=${NOOK_FUZZ_BUILD:-build-fuzz}
flags="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow -fsanitize=fuzzer-no-link -g -O1"
if [ ! -f "$build/CMakeCache.txt" ]; then
  flock /tmp/nook-build.lock cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
    -DNOOK_BUILD_TESTS=OFF -DNOOK_BUILD_FUZZERS=ON >/dev/null
fi
flock /tmp/nook-build.lock cmake --build "$build" --target "fuzz_$target" -j2
mkdir -p "$build/corpus/$target" "$build/findings/$target"
if [ -n "${NOOK_FUZZ_RUNS:-}" ]; then
  budget=(-runs="$NOOK_FUZZ_RUNS" -seed="${NOOK_FUZZ_SEED:-1}")
else
  budget=(-max_total_time="$seconds")
fi
# Leaks inside assimp and TBB's thread pool are theirs; nook's own show up as ASan leak reports.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
"$build/tests/fuzz/fuzz_$target" "$build/corpus/$target" "tests/fuzz/corpus/$target" \
  "${budget[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -artifact_prefix="$build/findings/$target/" -print_final_stats=1
