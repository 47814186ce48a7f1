#!/usr/bin/env bash
# Configures and builds the project into build/ (or $MCVR_BUILD_DIR).
# Usage: scripts/build.sh [extra cmake arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${MCVR_BUILD_DIR:-build}
build_type=${MCVR_BUILD_TYPE:-Release}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
