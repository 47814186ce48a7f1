#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds and tests with.
# Idempotent: packages already present are skipped, so a warm machine pays nothing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git ca-certificates
  libboost1.81-dev libglm-dev libopenimageio-dev nlohmann-json3-dev zlib1g-dev
  libgtest-dev libbenchmark-dev
  libzstd-dev libfftw3-dev libgdcm-dev libssl-dev openssl
  nginx wrk docker-compose
  libglfw3-dev libgl-dev xvfb xauth xdotool
  python3-matplotlib plastimatch
  chromium
)
# The web viewer's browser test also needs node with npm, from any source:
# a machine with NodeSource's nodejs has npm in it, and Debian's npm
# package would conflict with that.
command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
