#!/usr/bin/env bash
# The sanitizer suite (issue #18; scripts/test.sh runs it after the Release suite): builds in
# build-asan, with Debian's clang, ASan + UBSan + float-cast-overflow (GCC's `undefined` lacks it),
# only what the tests that take input need, runs those tests through CTest, then each libFuzzer
# target on its seed corpus for a fixed number of inputs from a fixed seed (scripts/fuzz.sh
# NOOK_FUZZ_RUNS: deterministic, so a finding fails CI every time or never; about 10-20 s each
# here). Any sanitizer report fails the run. NOOK_SANITIZE_JOBS sets the build's parallelism (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=build-asan
jobs=${NOOK_SANITIZE_JOBS:-$(nproc 2>/dev/null || echo 2)}

# The tests that read missions, plans and models: core (the readers, mission parsing), the CLI on
# hostile input (tests/reliability), `nook validate`, `nook info` and `nook check` (plan reading).
tests=()
for file in tests/core/*_test.cc tests/reliability/*_test.cc; do
  name=${file#tests/}
  tests+=("${name%_test.cc}")
done
tests+=(apps/validate apps/cli preflight/cli)
targets=(nook fuzz_mission fuzz_plan fuzz_mesh fuzz_point_cloud)
for test in "${tests[@]}"; do targets+=("test_${test/\//_}"); done
regex="^($(IFS='|'; echo "${tests[*]}"))\$"

# -O1 and line tables only (13 % less compile time than -g, and still symbolised reports).
# fuzzer-no-link gives the libraries libFuzzer's coverage, so the fuzz targets share this build.
# A unity build (CMakeLists.txt lists the folders that cannot) halves the compile time of core/.
sanitize="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer"
sanitize+=" -fsanitize=fuzzer-no-link"
# UBSan reports inside CGAL's headers are CGAL's (scripts/ubsan_ignore.txt says which).
sanitize+=" -fsanitize-ignorelist=$PWD/scripts/ubsan_ignore.txt"
start=$SECONDS
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$sanitize" -DCMAKE_CXX_FLAGS="$sanitize" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DCMAKE_EXE_LINKER_FLAGS="-fuse-ld=lld" -DCMAKE_UNITY_BUILD=ON \
  -DNOOK_BUILD_TESTS=ON -DNOOK_BUILD_FUZZERS=ON >/dev/null
configured=$SECONDS
cmake --build "$build" -j"$jobs" --target "${targets[@]}"
built=$SECONDS

# Leaks are checked too, but not those inside assimp and Mesa (scripts/lsan.supp says which).
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_init_order=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 900 -R "$regex"
tested=$SECONDS

# Inputs per target: mesh loading runs ~100 inputs/s under ASan here, the JSON readers ~2,000.
declare -A fuzz_runs=([mission]=20000 [plan]=20000 [mesh]=1500 [point_cloud]=5000)
for target in mission plan mesh point_cloud; do
  NOOK_FUZZ_BUILD="$build" NOOK_FUZZ_RUNS="${fuzz_runs[$target]}" bash scripts/fuzz.sh "$target" 0
done
fuzzed=$SECONDS
echo "sanitize: configure $((configured - start)) s, build $((built - configured)) s, ${#tests[@]} tests" \
     "$((tested - built)) s, fuzzing $((fuzzed - tested)) s" >&2
