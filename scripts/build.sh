#!/usr/bin/env bash
# Configures and builds the project into build/ (or $MCVR_BUILD_DIR), with
# the flags every script shares, so that the demo and the tests build into
# one folder without reconfiguring it: release build (or $MCVR_BUILD_TYPE)
# with warnings as errors (MCVR_WERROR=OFF to turn that off).
# Usage: scripts/build.sh [extra cmake arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${MCVR_BUILD_DIR:-build}
build_type=${MCVR_BUILD_TYPE:-Release}
werror=${MCVR_WERROR:-ON}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" -DMCVR_WERROR="$werror" "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
