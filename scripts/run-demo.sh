#!/usr/bin/env bash
# The main job on the embedded default volume (the engine CT in data/):
# install what is missing, build, start the server on data/, stream the
# engine's cloud to the native client, which writes its progressive frames
# and final images; then the offline path: preprocess the volume into an
# ordered point cloud and render its X-ray image and a progressive sequence.
# Results go to out/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out}
scripts/install-deps.sh
scripts/build.sh
build=${MCVR_BUILD_DIR:-build}
server=$build/server/mcvr-server
client=$build/client/mcvr-client
mkdir -p "$out"

# The server on a free loopback port (the `listening` log line names it).
"$server" serve --data data --cache "$out/cache" --port 0 2>"$out/server.log" &
server_pid=$!
trap 'kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
port=""
for _ in $(seq 100); do
  port=$(grep -o '"event":"listening".*"port":[0-9]*' "$out/server.log" | grep -o '[0-9]*$' || true)
  [ -n "$port" ] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$out/server.log" >&2; exit 1; }
  sleep 0.1
done
[ -n "$port" ] || { echo "demo: the server did not start; see $out/server.log" >&2; exit 1; }

# Stream until the image's RMS error is 2.5 gray levels (the server builds
# the 16M-sample cloud first, on this first request).
"$client" view "http://127.0.0.1:$port/api/v1/volumes/engine" --size 512x512 \
  --azimuth 30 --elevation 20 --target-error 2.5 --out "$out/stream"

"$server" preprocess data/engine.nhdr -o "$out/engine.mcpc" --samples 16M
"$server" render "$out/engine.mcpc" -o "$out/engine.png" --float "$out/engine.exr" \
  --size 512x512 --azimuth 30 --elevation 20 --progressive "$out/progressive"
echo "demo: streamed images in $out/stream/ (frame_*.png, final.png, final.exr, session.json);"
echo "      offline images in $out/ (engine.png, engine.exr, progressive/frame_*.png)"
