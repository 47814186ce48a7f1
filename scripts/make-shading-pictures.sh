#!/usr/bin/env bash
# The README's shading pictures: X-ray, depth-cued, shaded and
# surface-enhanced images of a CT volume at 1M and 16M samples, 256 x 256,
# written to docs/images/ (or the folder given second). Each 16M cloud is
# preprocessed once; the 1M images render its first 1M samples (every
# prefix of a cloud is itself an unbiased cloud).
#
#   scripts/make-shading-pictures.sh [VOLUME] [OUT_DIR]
#
# VOLUME defaults to the embedded engine CT (data/engine.nhdr, the same
# bytes as ../shared/data/engine.nhdr). Set MCVR_BUILD_DIR to use another
# build; the server is built first when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
volume=${1:-data/engine.nhdr}
out=${2:-docs/images}
server=${MCVR_BUILD_DIR:-build}/server/mcvr-server
[[ -x "$server" ]] || scripts/build.sh
name=$(basename "$volume" .nhdr)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"

# Hybrid sampling (Sec. 7): nearly QMC's evenness at MC's preprocessing cost.
"$server" preprocess "$volume" -o "$work/density.mcpc" --samples 16M --method hybrid --normals
"$server" preprocess "$volume" -o "$work/surface.mcpc" --samples 16M --method hybrid --normals \
  --surface-enhance

view=(--size 256x256 --azimuth 30 --elevation 20 --zoom 1.5)
for prefix in 1M 16M; do
  tag=$(echo "$prefix" | tr 'M' 'm')
  "$server" render "$work/density.mcpc" -o "$out/${name}_xray_$tag.png" --prefix "$prefix" \
    "${view[@]}"
  "$server" render "$work/density.mcpc" -o "$out/${name}_depth_$tag.png" --prefix "$prefix" \
    "${view[@]}" --mode depth --depth-cue exp --depth-strength 2
  "$server" render "$work/density.mcpc" -o "$out/${name}_shaded_$tag.png" --prefix "$prefix" \
    "${view[@]}" --mode shaded
  "$server" render "$work/surface.mcpc" -o "$out/${name}_surface_$tag.png" --prefix "$prefix" \
    "${view[@]}" --mode shaded
done
echo "pictures: $out/${name}_{xray,depth,shaded,surface}_{1m,16m}.png"
