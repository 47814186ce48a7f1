#!/usr/bin/env python3
"""A volume of many GiB from a cold page cache, through serve -> stream -> client.

    python3 bench/large_volume.py [--build build] [--size 2048] [--type uint16|float32]
                                  [--work DIR] [--json FILE] [--check] [--keep]

makes an N^3 ball phantom on disk with bench's mcvr-phantom (2048^3 uint16 is
16 GiB; its X-ray image has a closed form, core/reference/ball_phantom.h):
uint16 densities, or with --type float32 a signed field (density - 0.5; 1024^3
is 4 GiB) that the client asks to see through the density window -0.5,0.5,
measures the disk's sequential read speed on it with the file evicted from
the page cache (posix_fadvise DONTNEED after fsync), evicts it again, starts
`mcvr-server serve` on its folder and streams it with `mcvr-client view` at
512x512, azimuth 30, elevation 20, until the client's stopping rule (the
server's default 16M-sample cloud). It prints and, with --json, writes:

  disk read      the sequential read speed of the cold file, MB/s
  preprocess     the server's build of the default cloud: seconds, the bytes
                 it read from storage (/proc/PID/io), and that over the build
                 time against the disk's speed
  first image    the client's first frame, from its start; the target is the
                 file's read time at disk speed plus 2 s
  server memory  the server's peak resident set (VmHWM) against the cloud
                 file's size plus 1 GiB
  error          the client's final image against the exact image: measured
                 RMS against the image's own estimate (target: within 10 %)

--check exits non-zero when the memory or the error target is missed (the
tests run --size 512 --check, and --size 256 --type float32 --check); the speed targets depend on the machine and its
load, and are reported, not checked.
The phantom is kept between runs in --work (default: a folder of the system's
temporary directory, one for each --type) unless its size or type changed; --keep keeps the cache too.

Python 3 standard library only; Linux (/proc).
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VIEW = ["--size", "512x512", "--azimuth", "30", "--elevation", "20"]
MIB = 1 << 20


def tool(build, name):
    for sub in ("server", "client", "bench"):
        path = os.path.join(build, sub, name)
        if os.path.exists(path):
            return path
    sys.exit("large_volume: %s not found in %s; build the project first" % (name, build))


def evict(path):
    """Drops the file's pages from the page cache (they must be clean: fsync first)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
        os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
    finally:
        os.close(fd)


def disk_read_mb_s(path):
    evict(path)
    start = time.monotonic()
    total = 0
    with open(path, "rb", buffering=0) as f:
        while True:
            block = f.read(16 * MIB)
            if not block:
                break
            total += len(block)
    seconds = time.monotonic() - start
    evict(path)
    return total / seconds / 1e6


SAMPLE_BYTES = {"uint16": 2, "float32": 4}
NRRD_TYPE = {"uint16": "uint16", "float32": "float"}


def stored_type(header):
    """The type line of a phantom's NRRD header, or None where there is none."""
    try:
        with open(header) as f:
            m = re.search(r"^type: (\S+)$", f.read(), re.M)
    except OSError:
        return None
    return m.group(1) if m else None


def make_phantom(phantom, data, size, kind):
    header = os.path.join(data, "phantom.nhdr")
    raw = os.path.join(data, "phantom.raw")
    if (stored_type(header) == NRRD_TYPE[kind] and os.path.exists(raw)
            and os.path.getsize(raw) == SAMPLE_BYTES[kind] * size ** 3):
        return header, raw, None
    shutil.rmtree(data, ignore_errors=True)
    os.makedirs(data)
    start = time.monotonic()
    subprocess.run([phantom, "write", header, "--size", str(size), "--type", kind], check=True)
    return header, raw, time.monotonic() - start


def density_options(data):
    """The client's options that map the phantom's stored values to its densities."""
    with open(os.path.join(data, "phantom.json")) as f:
        window = json.load(f).get("window")
    return ["--density-window", "%g,%g" % tuple(window)] if window else []


def start_server(server, data, cache):
    log = open(os.path.join(cache, "server.log"), "w+")
    proc = subprocess.Popen([server, "serve", "--data", data, "--cache", cache, "--port", "0"],
                            stderr=log)
    for _ in range(600):
        log.seek(0)
        m = re.search(r'"event":"listening".*"port":(\d+)', log.read())
        if m:
            return proc, int(m.group(1)), log
        if proc.poll() is not None:
            sys.exit("large_volume: the server did not start; see " + log.name)
        time.sleep(0.05)
    sys.exit("large_volume: the server did not start within 30 s")


def proc_field(pid, name, field):
    with open("/proc/%d/%s" % (pid, name)) as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def build_record(log):
    log.seek(0)
    for line in log:
        if '"event":"job_done"' in line:
            return json.loads(line)
    return None


def stream(client, port, out, density):
    url = "http://127.0.0.1:%d/api/v1/volumes/phantom" % port
    start = time.monotonic()
    # The plain cloud, whose one build is what is measured against the disk
    # (the server gives volumes read in slabs the plain cloud for auto too).
    subprocess.run([client, "view", url, "--out", out, "--residual", "0"] + VIEW + density,
                   check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "session.json")) as f:
        session = json.load(f)
    session["wall_seconds"] = time.monotonic() - start
    return session


def measure(cfg, work):
    data, cache, view = (os.path.join(work, d) for d in ("data", "cache", "view"))
    header, raw, write_seconds = make_phantom(tool(cfg.build, "mcvr-phantom"), data, cfg.size,
                                              cfg.type)
    disk = disk_read_mb_s(raw)
    shutil.rmtree(cache, ignore_errors=True)
    os.makedirs(cache)
    proc, port, log = start_server(tool(cfg.build, "mcvr-server"), data, cache)
    try:
        session = stream(tool(cfg.build, "mcvr-client"), port, view, density_options(data))
        read_bytes = proc_field(proc.pid, "io", "read_bytes")
        peak_kib = proc_field(proc.pid, "status", "VmHWM")
    finally:
        proc.terminate()
        proc.wait()
    job = build_record(log) or sys.exit("large_volume: the server logged no cloud build")
    clouds = [os.path.join(d, f) for d, _, files in os.walk(cache) for f in files
              if f.endswith(".mcpc")]
    compare = subprocess.run([tool(cfg.build, "mcvr-phantom"), "image",
                              os.path.join(data, "phantom.json"),
                              "--compare", os.path.join(view, "final.exr")] + VIEW,
                             check=True, capture_output=True, text=True)
    file_bytes = os.path.getsize(raw)
    return {
        "size": cfg.size, "type": cfg.type, "density": " ".join(density_options(data)),
        "file_bytes": file_bytes, "write_seconds": write_seconds,
        "disk_mb_s": disk, "build_seconds": job["seconds"], "read_bytes": read_bytes,
        "build_read_mb_s": read_bytes / job["seconds"] / 1e6,
        "first_frame_seconds": session["first_frame_seconds"],
        "read_time_seconds": file_bytes / (disk * 1e6),
        "peak_rss_bytes": peak_kib * 1024, "cloud_bytes": sum(map(os.path.getsize, clouds)),
        "samples": session["samples"], "stream_bytes": session["bytes"],
        "estimated_rms_gray": session["estimated_rms_gray"],
        "measured_rms_gray": json.loads(compare.stdout)["rms_gray"],
    }


def targets(r):
    """(name, measured, target, met, checked) for each of the benchmark's targets;
    `checked` ones do not depend on the machine's speed."""
    ratio = r["measured_rms_gray"] / r["estimated_rms_gray"]
    return [
        ("preprocessing read speed / disk", r["build_read_mb_s"] / r["disk_mb_s"], ">= 0.7",
         r["build_read_mb_s"] >= 0.7 * r["disk_mb_s"], False),
        ("first image (s)", r["first_frame_seconds"],
         "<= %.1f" % (r["read_time_seconds"] + 2.0),
         r["first_frame_seconds"] <= r["read_time_seconds"] + 2.0, False),
        ("peak server memory (GiB)", r["peak_rss_bytes"] / 2 ** 30,
         "<= %.2f" % ((r["cloud_bytes"] + 2 ** 30) / 2 ** 30),
         r["peak_rss_bytes"] <= r["cloud_bytes"] + 2 ** 30, True),
        ("measured / estimated RMS", ratio, "0.9 .. 1.1", 0.9 <= ratio <= 1.1, True),
    ]


def report(r):
    gib = r["file_bytes"] / 2 ** 30
    print("volume         %d^3 %s ball phantom, %.2f GiB %s"
          % (r["size"], r["type"], gib, r["density"]))
    print("disk read      %.0f MB/s sequential, cold" % r["disk_mb_s"])
    print("preprocess     %.1f s, read %.2f GiB from storage at %.0f MB/s"
          % (r["build_seconds"], r["read_bytes"] / 2 ** 30, r["build_read_mb_s"]))
    print("first image    %.2f s after the client started (file at disk speed: %.1f s)"
          % (r["first_frame_seconds"], r["read_time_seconds"]))
    print("server memory  %.2f GiB peak resident, cloud %.2f GiB"
          % (r["peak_rss_bytes"] / 2 ** 30, r["cloud_bytes"] / 2 ** 30))
    print("stream         %d samples, %.1f MB" % (r["samples"], r["stream_bytes"] / 1e6))
    print("error          %.3f gray measured against the closed form, %.3f estimated"
          % (r["measured_rms_gray"], r["estimated_rms_gray"]))
    for name, value, target, met, _ in targets(r):
        print("target         %-32s %8.3f  %-12s %s" % (name, value, target,
                                                       "met" if met else "MISSED"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--type", choices=sorted(SAMPLE_BYTES), default="uint16",
                    help="uint16 densities, or a signed float32 field seen through a window")
    ap.add_argument("--work", help="where the phantom is kept (default: mcvr-large-volume, "
                    "or mcvr-large-volume-float32, in the system's temporary directory)")
    ap.add_argument("--json", help="write the figures to this file")
    ap.add_argument("--check", action="store_true", help="fail when a target is missed")
    ap.add_argument("--keep", action="store_true", help="keep the server's cache")
    cfg = ap.parse_args()
    cfg.work = cfg.work or os.path.join(tempfile.gettempdir(), "mcvr-large-volume" +
                                        ("" if cfg.type == "uint16" else "-" + cfg.type))
    os.makedirs(cfg.work, exist_ok=True)
    r = measure(cfg, cfg.work)
    r["targets"] = [{"name": n, "value": v, "target": t, "met": m, "checked": c}
                    for n, v, t, m, c in targets(r)]
    report(r)
    if cfg.json:
        with open(cfg.json, "w") as f:
            json.dump(r, f, indent=1)
    if not cfg.keep:
        shutil.rmtree(os.path.join(cfg.work, "cache"), ignore_errors=True)
    if cfg.check and not all(t["met"] for t in r["targets"] if t["checked"]):
        sys.exit("large_volume: a target was missed")


if __name__ == "__main__":
    main()
