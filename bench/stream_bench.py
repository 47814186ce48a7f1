#!/usr/bin/env python3
"""Bandwidth adaptation of the stream, through a throttling TCP proxy on loopback.

    python3 bench/stream_bench.py [--build build] [--rates 1,10,100] [--latency-ms 10]
                                  [--interval 250] [--seconds 8] [--size 256x256]

starts `mcvr-server serve --data data` on a free port, builds the engine's
default cloud with one direct client run, then for each rate (Mbit/s) puts a
proxy between `mcvr-client view` and the server and streams a prefix sized to
take about --seconds at that rate. The proxy is a token bucket (the rate, a
16 KiB burst) on the server-to-client direction and a fixed one-way latency on
both directions. It prints, per rate:

  frames        frames received
  interval      median and 10..90th percentile of the time between frames
                after the first three (the ramp from one chunk), against the
                target --interval
  first frame   from the `stream` request to the first frame, against one
                target interval plus two round trips
  bytes         frame bytes received, against the bytes of the whole chunks the
                stopping rule needed (the budget rounded up to a chunk, plus
                the 72-byte frame headers)
  goodput       the client's bytes over its streaming time

Python 3 standard library only.
"""

import argparse
import asyncio
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time

CHUNK_SAMPLES = 65536
CHUNK_BYTES = 12 + 6 * CHUNK_SAMPLES + 4  # plain unorm16 chunk, magic to CRC
FRAME_HEADER = 72


class ThrottlingProxy:
    """A TCP proxy on 127.0.0.1: token bucket downstream, latency both ways."""

    def __init__(self, target_port, rate_bytes, latency_s, burst=16384):
        self.target_port = target_port
        self.rate = rate_bytes
        self.latency = latency_s
        self.burst = burst
        self.port = None
        self.loop = asyncio.new_event_loop()
        self.ready = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        self.ready.wait()

    def _run(self):
        asyncio.set_event_loop(self.loop)
        server = self.loop.run_until_complete(
            asyncio.start_server(self._client, "127.0.0.1", 0))
        self.port = server.sockets[0].getsockname()[1]
        self.server = server
        self.ready.set()
        self.loop.run_forever()

    def stop(self):
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(timeout=5)

    async def _client(self, reader, writer):
        try:
            up_reader, up_writer = await asyncio.open_connection("127.0.0.1", self.target_port)
        except OSError:
            writer.close()
            return
        await asyncio.gather(self._pipe(reader, up_writer, None),
                             self._pipe(up_reader, writer, self.rate),
                             return_exceptions=True)

    async def _pipe(self, reader, writer, rate):
        # Bytes are read, held for the latency (in order, by a queue of
        # release times), and written no faster than the token bucket allows.
        queue = asyncio.Queue()

        async def delayed_writer():
            tokens, last = float(self.burst), time.monotonic()
            while True:
                item = await queue.get()
                if item is None:
                    break
                due, data = item
                wait = due - time.monotonic()
                if wait > 0:
                    await asyncio.sleep(wait)
                view = memoryview(data)
                while view:
                    if rate is None:
                        writer.write(view)
                        break
                    now = time.monotonic()
                    tokens = min(self.burst, tokens + (now - last) * rate)
                    last = now
                    if tokens < 1:
                        await asyncio.sleep(min(0.05, (1 - tokens) / rate + 0.0005))
                        continue
                    n = min(len(view), int(tokens))
                    writer.write(view[:n])
                    tokens -= n
                    view = view[n:]
                    await writer.drain()
                await writer.drain()
            writer.close()

        task = asyncio.ensure_future(delayed_writer())
        try:
            while True:
                data = await reader.read(65536)
                if not data:
                    break
                await queue.put((time.monotonic() + self.latency, data))
        finally:
            await queue.put(None)
            await task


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


def run_client(client_bin, port, out, samples, size, interval):
    url = "http://127.0.0.1:%d/api/v1/volumes/engine" % port
    cmd = [client_bin, "view", url, "--size", size, "--samples", str(samples),
           "--interval", str(interval), "--out", out]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "session.json")) as f:
        session = json.load(f)
    with open(os.path.join(out, "stream.csv")) as f:
        frames = [(float(r["seconds"]), int(r["bytes"])) for r in csv.DictReader(f)]
    return session, frames


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(p * (len(values) - 1) + 0.5))]


def report(rate, session, frames, interval_ms, latency_s, budget):
    # Steady state: the intervals after the first three frames, which ramp
    # up from one chunk while the server learns the link.
    intervals = [1000 * (b[0] - a[0]) for a, b in zip(frames[3:], frames[4:])]
    chunks = -(-budget // CHUNK_SAMPLES)
    needed = chunks * CHUNK_BYTES + len(frames) * FRAME_HEADER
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
    p.add_argument("-v", "--verbose", action="store_true", help="print every frame too")
    a = p.parse_args()
    server_bin = os.path.join(a.build, "server", "mcvr-server")
    client_bin = os.path.join(a.build, "client", "mcvr-client")
    with tempfile.TemporaryDirectory(prefix="mcvr_stream_bench_") as tmp:
        proc, port = start_server(server_bin, a.data, tmp)
        try:
            run_client(client_bin, port, os.path.join(tmp, "warm"), CHUNK_SAMPLES, a.size,
                       a.interval)
            print("one-way latency %g ms, target interval %g ms, %s image, 64K-sample chunks "
                  "of %d bytes" % (a.latency_ms, a.interval, a.size, CHUNK_BYTES))
            for rate in [float(r) for r in a.rates.split(",")]:
                rate_bytes = rate * 1e6 / 8
                budget = max(CHUNK_SAMPLES, int(rate_bytes * a.seconds / 6))
                proxy = ThrottlingProxy(port, rate_bytes, a.latency_ms / 1000)
                try:
                    session, frames = run_client(client_bin, proxy.port,
                                                 os.path.join(tmp, "r%g" % rate), budget,
                                                 a.size, a.interval)
                finally:
                    proxy.stop()
                report(rate, session, frames, a.interval, a.latency_ms / 1000, budget)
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
