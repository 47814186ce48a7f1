#!/usr/bin/env bash
# Runs one of the browser tests (an .mjs file of this folder) for ctest:
# installs playwright-core with `npm ci` into the build folder (once per
# package-lock.json), then runs the test with ARGS and a work folder of its
# own. Exits 77 (ctest's skip) with the reason printed when node, npm or
# Debian's chromium is missing; every other problem is a failure.
# Usage: run_browser_test.sh SOURCE_DIR WORK_DIR SCRIPT.mjs [ARGS...]
set -euo pipefail
src=$1 work=$2 script=$3
shift 3

for tool in node npm; do
  if ! command -v "$tool" >/dev/null; then
    echo "SKIP: $tool is not installed (apt-get install nodejs npm)"
    exit 77
  fi
done
if [ ! -x /usr/bin/chromium ]; then
  echo "SKIP: /usr/bin/chromium is not installed (scripts/install-deps.sh installs it)"
  exit 77
fi

mkdir -p "$work"
if ! cmp -s "$src/package-lock.json" "$work/package-lock.json" || [ ! -d "$work/node_modules" ]; then
  cp "$src/package.json" "$src/package-lock.json" "$work/"
  (cd "$work" && npm ci --no-audit --no-fund --loglevel=error)
fi
cp "$src"/*.mjs "$work/"
cd "$work"
exec node "$script" "$@" "$work/${script%.mjs}-run"
