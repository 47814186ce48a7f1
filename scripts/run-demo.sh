#!/usr/bin/env bash
# The main job on the embedded default volume (the engine CT in data/):
# install what is missing, build, preprocess the volume into an ordered
# point cloud, and render its X-ray image and a progressive sequence.
# Results go to out/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out}
scripts/install-deps.sh
scripts/build.sh
server=${MCVR_BUILD_DIR:-build}/server/mcvr-server
mkdir -p "$out"
"$server" preprocess data/engine.nhdr -o "$out/engine.mcpc" --samples 16M
"$server" render "$out/engine.mcpc" -o "$out/engine.png" --float "$out/engine.exr" \
  --size 512x512 --azimuth 30 --elevation 20 --progressive "$out/progressive"
echo "demo: images in $out/ (engine.png, engine.exr, progressive/frame_*.png)"
