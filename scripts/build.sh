#!/usr/bin/env bash
# Installs the dependencies (when missing) and builds nook in build/ (Release, Ninja).
# Extra arguments go to CMake's configure step (e.g. -DNOOK_BUILD_BENCHMARKS=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$jobs"
