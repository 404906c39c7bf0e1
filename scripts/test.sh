#!/usr/bin/env bash
# Quick start 2: install, build, and run the whole test suite (CTest; real data from ../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j"$jobs" "$@"
