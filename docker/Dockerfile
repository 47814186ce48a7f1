# Multi-stage image: build with the same install script as the README and CI,
# then a slim Debian 12 runtime with the installed tree (mcvr-server,
# mcvr-client, the web viewer) and the embedded volume, run as the
# unprivileged user mcvr.
# Build from the repository root: docker build -f docker/Dockerfile .
FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/
RUN scripts/install-deps.sh
COPY . .
# No --window in the container (no display there), so the runtime needs no GL.
# The install tree puts the web viewer where the installed server looks for
# it (../share/mcvr/web beside bin/).
RUN MCVR_BUILD_DIR=/build scripts/build.sh -DMCVR_BUILD_TESTS=OFF -DMCVR_BUILD_BENCH=OFF -DMCVR_WINDOW=OFF \
 && cmake --install /build --prefix /opt/mcvr

FROM debian:12-slim AS runtime
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libopenimageio2.4 zlib1g libzstd1 libfftw3-double3 libgdcm3.0 libssl3 \
 && rm -rf /var/lib/apt/lists/*
# A user of its own, not root; the cache folder is its, so a named volume
# mounted there starts out writable by it.
RUN useradd --system --uid 10001 --user-group --home-dir /var/cache/mcvr --shell /usr/sbin/nologin mcvr \
 && install -d -o mcvr -g mcvr /var/cache/mcvr
COPY --from=build /opt/mcvr/ /usr/local/
COPY data /usr/share/mcvr/data
USER mcvr
ENTRYPOINT ["mcvr-server"]
CMD ["--help"]
