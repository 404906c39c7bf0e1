#!/usr/bin/env bash
# Quick start 1: install, build, and run the demo on the bundled tower (assets/tower) into out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/apps/nook demo --out out/demo "$@"
