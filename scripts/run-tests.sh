#!/usr/bin/env bash
# Installs what is missing, builds as scripts/build.sh does (the demo's
# folder and flags: warnings as errors), and runs the whole test suite.
# Extra arguments go to ctest (for example -L stability).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
cd "${MCVR_BUILD_DIR:-build}"
ctest --output-on-failure -j "$(nproc)" "$@"
