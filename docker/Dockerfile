# Multi-stage image: build with the same install script as the README and CI,
# then a slim Debian 12 runtime with mcvr-server, mcvr-client and the
# embedded volume.
# Build from the repository root: docker build -f docker/Dockerfile .
FROM debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/
RUN scripts/install-deps.sh
COPY . .
# No --window in the container (no display there), so the runtime needs no GL.
RUN MCVR_BUILD_DIR=/build scripts/build.sh -DMCVR_BUILD_TESTS=OFF -DMCVR_BUILD_BENCH=OFF -DMCVR_WINDOW=OFF

FROM debian:12-slim AS runtime
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libopenimageio2.4 zlib1g libzstd1 libfftw3-double3 libgdcm3.0 libssl3 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/server/mcvr-server /usr/local/bin/mcvr-server
COPY --from=build /build/client/mcvr-client /usr/local/bin/mcvr-client
COPY data /usr/share/mcvr/data
ENTRYPOINT ["mcvr-server"]
CMD ["--help"]
