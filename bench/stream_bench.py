#!/usr/bin/env python3
"""Bandwidth adaptation of the stream, through a throttling TCP proxy on loopback.

    python3 bench/stream_bench.py [--build build] [--rates 1,10,100] [--latency-ms 10]
                                  [--interval 250] [--seconds 8] [--size 256x256]
                                  [--residual K]

starts `mcvr-server serve --data data` on a free port, builds the engine's
default cloud with one direct client run, then for each rate (Mbit/s) puts a
proxy between `mcvr-client view` and the server and streams a prefix sized to
take about --seconds at that rate. The proxy is bench/throttle-proxy: each
direction a token bucket of the rate and a fixed one-way latency, with at most
1 MiB in flight. It prints, per rate:

  frames        frames received
  interval      median and 10..90th percentile of the time between frames
                after the first three (the ramp from one chunk), against the
                target --interval
  first frame   from the `stream` request to the first frame, against one
                target interval plus two round trips
  bytes         frame bytes received, against the bytes of the whole chunks the
                stopping rule needed (the budget rounded up to a chunk, read
                from the cloud file's chunk prefixes, plus the 72-byte frame
                headers)
  goodput       the client's bytes over its streaming time

With --residual K the clouds are the residual ones of coarse factor K: their
first frames are the coarse grid's preview and the coarse grid
(session.json's preview_bytes and coarse_bytes), which the bytes needed
count too.

Python 3 standard library only.
"""

import argparse
import csv
import json
import os
import re
import statistics
import struct
import subprocess
import sys
import tempfile
import time

FRAME_HEADER = 72
WARM_SAMPLES = 65536


COARSE_MAGICS = (b"CRSE", b"CRS2")


def cloud_chunks(path):
    """(samples, bytes) of each chunk of a .mcpc file, magic to CRC, from the
    12-byte chunk prefixes (core/cloud/cloud_format.h), past a residual
    cloud's coarse section (core/cloud/coarse_section.h)."""
    chunks = []
    with open(path, "rb") as f:
        magic, _version, json_len = struct.unpack("<8sII", f.read(16))
        if magic != b"MCPCLOUD":
            sys.exit(path + " is not a point cloud")
        f.seek(json_len + 4, os.SEEK_CUR)
        head = f.read(8)
        if head[:4] in COARSE_MAGICS:
            f.seek(struct.unpack("<I", head[4:])[0] + 4, os.SEEK_CUR)
        else:
            f.seek(-len(head), os.SEEK_CUR)
        while True:
            prefix = f.read(12)
            if len(prefix) < 12:
                return chunks
            _magic, count, payload = struct.unpack("<III", prefix)
            chunks.append((count, 12 + payload + 4))
            f.seek(payload + 4, os.SEEK_CUR)


def needed_bytes(chunks, budget):
    """Bytes of the whole chunks that hold the first `budget` samples."""
    samples = total = 0
    for count, size in chunks:
        if samples >= budget:
            break
        samples += count
        total += size
    return total


class ThrottlingProxy:
    """bench/throttle-proxy (throttle_proxy.h) between the client and the server:
    a token bucket of the rate and the one-way latency, each direction."""

    def __init__(self, proxy_bin, target_port, rate_bits, latency_ms):
        self.proc = subprocess.Popen(
            [proxy_bin, "--upstream", str(target_port), "--rate", "%g" % rate_bits,
             "--latency-ms", "%g" % latency_ms], stdout=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        m = re.search(r'"port":(\d+)', line)
        if not m:
            self.proc.kill()
            sys.exit("throttle-proxy did not start: " + line)
        self.port = int(m.group(1))

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=15)


def start_server(server_bin, data, cache):
    log = open(os.path.join(cache, "server.log"), "w+")
    proc = subprocess.Popen([server_bin, "serve", "--data", data, "--cache", cache,
                             "--port", "0"], stderr=log)
    for _ in range(200):
        log.seek(0)
        m = re.search(r'"event":"listening".*"port":(\d+)', log.read())
        if m:
            return proc, int(m.group(1))
        if proc.poll() is not None:
            sys.exit("the server did not start: see " + log.name)
        time.sleep(0.05)
    sys.exit("the server did not start within 10 s")


def run_client(client_bin, port, out, samples, size, interval, residual):
    url = "http://127.0.0.1:%d/api/v1/volumes/engine" % port
    cmd = [client_bin, "view", url, "--size", size, "--samples", str(samples),
           "--interval", str(interval), "--out", out]
    # The plain cloud unless asked: the client's default (auto) would choose.
    cmd += ["--residual", residual or "0"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "session.json")) as f:
        session = json.load(f)
    with open(os.path.join(out, "stream.csv")) as f:
        frames = [(float(r["seconds"]), int(r["bytes"])) for r in csv.DictReader(f)]
    return session, frames


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(p * (len(values) - 1) + 0.5))]


def report(rate, session, frames, interval_ms, latency_s, budget, chunks):
    # Steady state: the intervals after the first three frames, which ramp
    # up from one chunk while the server learns the link.
    intervals = [1000 * (b[0] - a[0]) for a, b in zip(frames[3:], frames[4:])]
    needed = needed_bytes(chunks, budget) + len(frames) * FRAME_HEADER
    # A residual stream's preview and coarse frames, whose headers the frame
    # count has already.
    for key in ("coarse_bytes", "preview_bytes"):
        if session.get(key):
            needed += session[key] - FRAME_HEADER
    first_limit = interval_ms + 4000 * latency_s
    seconds = frames[-1][0] - frames[0][0] if len(frames) > 1 else 0.0
    goodput = 8e-6 * (frames[-1][1] - frames[0][1]) / seconds if seconds > 0 else 0.0
    print("%4g Mbit/s  frames %3d  interval %s ms (target %g)  first frame %.0f ms "
          "(limit %.0f)  bytes %d (needed %d, %+d)  goodput %.2f Mbit/s" % (
              rate, len(frames),
              "%.0f [%.0f..%.0f]" % (statistics.median(intervals), percentile(intervals, 0.1),
                                     percentile(intervals, 0.9)) if intervals else "-",
              interval_ms, 1000 * session["first_frame_seconds"], first_limit,
              session["bytes"], needed, session["bytes"] - needed, goodput))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.environ.get("MCVR_BUILD_DIR", "build"))
    p.add_argument("--data", default="data")
    p.add_argument("--rates", default="1,10,100", help="Mbit/s, comma-separated")
    p.add_argument("--latency-ms", type=float, default=10.0, help="one-way latency")
    p.add_argument("--interval", type=float, default=250.0, help="target frame interval, ms")
    p.add_argument("--seconds", type=float, default=8.0, help="stream length at each rate")
    p.add_argument("--size", default="256x256")
    p.add_argument("--residual", help="stream the residual cloud of coarse factor K")
    p.add_argument("-v", "--verbose", action="store_true", help="print every frame too")
    a = p.parse_args()
    server_bin = os.path.join(a.build, "server", "mcvr-server")
    client_bin = os.path.join(a.build, "client", "mcvr-client")
    proxy_bin = os.path.join(a.build, "bench", "throttle-proxy")
    with tempfile.TemporaryDirectory(prefix="mcvr_stream_bench_") as tmp:
        proc, port = start_server(server_bin, a.data, tmp)
        try:
            warm, _ = run_client(client_bin, port, os.path.join(tmp, "warm"), WARM_SAMPLES,
                                 a.size, a.interval, a.residual)
            chunks = cloud_chunks(os.path.join(tmp, "clouds", warm["cloud"] + ".mcpc"))
            per_sample = sum(b for _, b in chunks) / sum(n for n, _ in chunks)
            print("one-way latency %g ms, target interval %g ms, %s image, chunks of %s samples, "
                  "first %d bytes, %.2f bytes a sample" % (
                      a.latency_ms, a.interval, a.size,
                      "..".join(str(n) for n in sorted({chunks[0][0], max(n for n, _ in chunks)})),
                      chunks[0][1], per_sample))
            for rate in [float(r) for r in a.rates.split(",")]:
                rate_bytes = rate * 1e6 / 8
                budget = max(WARM_SAMPLES, int(rate_bytes * a.seconds / per_sample))
                budget = min(budget, sum(n for n, _ in chunks))  # at most the whole cloud
                proxy = ThrottlingProxy(proxy_bin, port, rate * 1e6, a.latency_ms)
                try:
                    session, frames = run_client(client_bin, proxy.port,
                                                 os.path.join(tmp, "r%g" % rate), budget,
                                                 a.size, a.interval, a.residual)
                finally:
                    proxy.stop()
                report(rate, session, frames, a.interval, a.latency_ms / 1000, budget, chunks)
                if a.verbose:
                    last = (0.0, 0)
                    for t, b in frames:
                        print("    at %7.3f s  %9d bytes  (+%.0f ms)" % (t, b - last[1],
                                                                       1000 * (t - last[0])))
                        last = (t, b)
        finally:
            proc.terminate()
            proc.wait(timeout=15)


if __name__ == "__main__":
    main()
