#!/usr/bin/env bash
# Quick start 2: install, build, and run the whole test suite (CTest; real data from ../shared/data),
# then the sanitizer suite (scripts/sanitize.sh: ASan + UBSan build of the input-taking tests, fuzzing;
# NOOK_SANITIZE=0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j"$jobs" "$@"
if [ "${NOOK_SANITIZE:-1}" != 0 ]; then bash scripts/sanitize.sh; fi
