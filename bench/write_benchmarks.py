#!/usr/bin/env python3
"""Runs the project's benchmarks and writes docs/benchmarks.md whole.

    python3 bench/write_benchmarks.py [--build build] [--out docs/benchmarks.md]
        [--quick] [--only SECTION,...] [--skip SECTION,...] [--repetitions N]
        [--no-readme]

Run it from anywhere in a built tree (scripts/build.sh); it runs, in one
session so that every ratio compares figures measured side by side:

  anchors   ../shared/anchors/run.sh, the bare scatter loops the renderer is
            measured against (the file says so when that folder is absent)
  bench     mcvr-server bench --json, Monte Carlo and quasi-Monte Carlo, on
            data/engine.nhdr and on every ../shared/data/*.nhdr
  gbench    the Google Benchmark programs in BUILD/bench behind the headline
            figures, with --benchmark_repetitions; medians
  shaded    mcvr-server render --mode shaded of a 16M cloud with normals at
            512x512, repeated; the median of the render time it prints
  chunks    bench_chunks --table: bytes a sample of set-coded chunks
  residual  bench_residual_bytes: bytes on the wire to 1 gray level measured
            against the exact reference, the residual cloud (K = 2) of the
            engine (and, without --quick, of ../shared/data's foot and CT
            head) against its plain cloud, streamed on loopback; and the
            first image of the engine's residual stream at 1 Mbit/s
            (bench/stream_bench.py --residual 2)
  stream    bench/stream_bench.py: the stream through a throttled link
  http      the image endpoint under wrk (bench/http/*.lua), with /healthz
            asked beside the renders
  replicas  docker/nginx.conf on loopback in front of one and of three serve
            replicas over one cache folder: renders of distinct views under
            wrk and three clients streaming at once, then three replicas with
            the one streaming killed (SIGKILL)
  remap     a new window of the engine, one after another: the cloud's build
            and the 256x256 image's arrival, with the volume held in memory
            (--volume-memory-mb) and without
  large     bench/large_volume.py: a 2048^3 uint16 phantom (16 GiB; 512^3 with
            --quick) from a cold page cache through serve, stream and client
  tests     the figures the accuracy and stability tests print (ctest -V)

It takes about 15 minutes on two cores; --quick runs the engine alone with
fewer repetitions and shorter streams (about 5 minutes). The output file is
replaced, never appended to: it is the record of one run, with the date,
the machine (CPU model, logical CPUs, memory, load average before and
after), the commit and whether the tree was dirty, and the build type.

The README's table of headline figures, between the comment lines
<!-- headline-figures:begin --> and <!-- headline-figures:end -->, is
rewritten from the same run when the run measured every figure in it (a
full run without --only or --skip), so that the README's figures are always
those of docs/benchmarks.md; --no-readme leaves the README alone.

Python 3 standard library only.
"""

import argparse
import contextlib
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from datetime import datetime, timezone

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SECTIONS = ("anchors", "bench", "gbench", "shaded", "chunks", "residual", "stream", "http",
            "replicas", "remap", "hu", "large", "tests")
BEGIN = "<!-- headline-figures:begin -->"
END = "<!-- headline-figures:end -->"
SHARED = os.path.join(ROOT, "..", "shared")


def note(text):
    print("write_benchmarks: " + text, file=sys.stderr, flush=True)


def run(cmd, timeout=900, check=True, **kw):
    """Runs cmd from the repository root and returns its standard output."""
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout, **kw)
    if check and done.returncode != 0:
        raise RuntimeError("%s failed (exit %d):\n%s%s" % (" ".join(cmd), done.returncode,
                                                          done.stdout[-2000:], done.stderr[-2000:]))
    return done.stdout


def scrub(text):
    """Keeps this machine's folders out of the record: temporary files become …/NAME and the
    tree's own paths relative ones."""
    text = re.sub(re.escape(tempfile.gettempdir()) + r"/[^\s:'\"]*/", "…/", text)
    return text.replace(ROOT + "/", "").replace(ROOT, ".")


def median(values):
    return statistics.median(values) if values else None


# ---- The machine and the tree ---------------------------------------------------------------

def read_text(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def cpu_info():
    text = read_text("/proc/cpuinfo")
    model = re.search(r"^model name\s*:\s*(.+)$", text, re.M)
    flags = re.search(r"^flags\s*:\s*(.+)$", text, re.M)
    flags = set(flags.group(1).split()) if flags else set()
    vector = [f for f in ("avx2", "avx512f", "avx512bw", "avx512vbmi2") if f in flags]
    return {"model": model.group(1).strip() if model else "unknown",
            "cpus": len(re.findall(r"^processor\s*:", text, re.M)) or os.cpu_count(),
            "vector": " ".join(vector) or "none of avx2, avx512"}


def memory_gib():
    m = re.search(r"^MemTotal:\s*(\d+) kB", read_text("/proc/meminfo"), re.M)
    return int(m.group(1)) / 2**20 if m else 0.0


def load_average():
    return " ".join(read_text("/proc/loadavg").split()[:3]) or "unknown"


def cmake_cache(build, key):
    m = re.search(r"^%s:[A-Z]+=(.*)$" % re.escape(key),
                  read_text(os.path.join(build, "CMakeCache.txt")), re.M)
    return m.group(1) if m else ""


def tree_state(build):
    commit = run(["git", "rev-parse", "HEAD"], check=False).strip() or "unknown"
    dirty = run(["git", "status", "--porcelain", "--untracked-files=no"], check=False).strip()
    compiler = cmake_cache(build, "CMAKE_CXX_COMPILER")
    version = run([compiler, "--version"], check=False).splitlines()[:1] if compiler else []
    return {"commit": commit, "dirty": bool(dirty),
            "build_type": cmake_cache(build, "CMAKE_BUILD_TYPE") or "unknown",
            "compiler": version[0] if version else "unknown"}


# ---- Anchors --------------------------------------------------------------------------------

def run_anchors(cfg):
    script = os.path.join(SHARED, "anchors", "run.sh")
    if not os.path.isfile(script):
        return {"absent": True}
    out = run(["bash", script, "", str(cfg.anchor_reps)], timeout=600)
    rows = []
    for line in out.splitlines():
        if line.startswith("variant") or len(line) < 30:
            continue
        rest = line[25:].split()
        rows.append({"variant": line[:24].strip(), "order": rest[0], "side": int(rest[2]),
                     "threads": int(rest[3]), "bytes": float(rest[4]),
                     "median_hz": float(rest[5]), "best_hz": float(rest[6])})
    return {"absent": False, "rows": rows}


def anchor_hz(anchors, prefix, side=512):
    """The median rate of the anchor variant at `side`, on the most threads it ran."""
    rows = [r for r in (anchors or {}).get("rows", [])
            if r["variant"].startswith(prefix) and r["side"] == side and r["order"] == "shuf"]
    return max(rows, key=lambda r: r["threads"])["median_hz"] if rows else None


# ---- mcvr-server bench ----------------------------------------------------------------------

def bench_volumes(cfg):
    volumes = [("engine", "data/engine.nhdr", cfg.bench_repeat)]
    data = os.path.join(SHARED, "data")
    if not cfg.quick and os.path.isdir(data):
        for name in sorted(os.listdir(data)):
            if name.endswith(".nhdr") and name != "engine.nhdr":
                volumes.append((name[:-5], os.path.join(data, name), cfg.shared_repeat))
    return volumes


def run_bench(cfg):
    rows = []
    for name, path, repeat in bench_volumes(cfg):
        for method in ("mc", "qmc"):
            note("mcvr-server bench %s --method %s" % (name, method))
            # The anchors run once, in their own section.
            out = run([cfg.server, "bench", path, "--method", method, "--repeat", str(repeat),
                       "--no-anchors", "--json"])
            r = json.loads(out.strip().splitlines()[-1])
            r["name"] = name
            rows.append(r)
    return rows


def bench_row(rows, name, method):
    return next((r for r in rows or [] if r["name"] == name and r["method"] == method), None)


# ---- Google Benchmark programs --------------------------------------------------------------

GBENCH = (
    ("bench_render", r"BM_(BareLoop/512|AccumulatorAdd/side:512/perspective:0)", True),
    ("bench_shading", r"BM_(ShadedBareLoop|ShadedRender)/(1048576|16777216)", True),
    ("bench_shading", r"BM_NormalPass/4194304", True),
    ("bench_preprocess", r"BM_Preprocess/(mc|hybrid|qmc)/16777216", True),
    ("bench_preprocess", r"BM_Preprocess/(mc|qmc)_scalar/16777216", False),
    ("bench_preprocess", r"BM_FirstTouch96MiB", False),
    ("bench_chunks", r"BM_(DecodeBatches|DecodeIntoImage|DecodeThenRender|RenderUnorm16)/", True),
)


def run_gbench(cfg):
    results = {}
    for program, pattern, in_quick in GBENCH:
        exe = os.path.join(cfg.build, "bench", program)
        if cfg.quick and not in_quick:
            continue
        if not os.access(exe, os.X_OK):
            results.setdefault("missing", []).append(program)
            continue
        note("%s --benchmark_filter='%s'" % (program, pattern))
        out = run([exe, "--benchmark_filter=" + pattern,
                   "--benchmark_repetitions=%d" % cfg.repetitions,
                   "--benchmark_report_aggregates_only=true", "--benchmark_format=json"])
        for b in json.loads(out)["benchmarks"]:
            if b.get("aggregate_name") == "median" and not b.get("error_occurred"):
                results[b["run_name"]] = b
    return results


def gbench_ms(results, name, field="real_time"):
    b = (results or {}).get(name)
    if not b:
        return None
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b[field] * scale


# ---- Shaded rendering -----------------------------------------------------------------------

def run_shaded(cfg, work):
    cloud = os.path.join(work, "shaded.mcpc")
    note("preprocess data/engine.nhdr --normals (16M samples)")
    run([cfg.server, "preprocess", "data/engine.nhdr", "-o", cloud, "--samples", "16M",
         "--normals", "--format", "v1"])
    times = {}
    for mode in ("shaded", "xray"):
        seconds = []
        for _ in range(cfg.render_repeat):
            out = run([cfg.server, "render", cloud, "-o", os.path.join(work, mode + ".png"),
                       "--size", "512x512", "--azimuth", "30", "--elevation", "20",
                       "--mode", mode])
            seconds.append(float(re.search(r"^render\s+([0-9.]+) s", out, re.M).group(1)))
        times[mode] = {"median_s": median(seconds), "runs": seconds}
    return {"cloud_mb": os.path.getsize(cloud) / 1e6, **times}


# ---- Bytes a sample -------------------------------------------------------------------------

def run_chunks_table(cfg):
    exe = os.path.join(cfg.build, "bench", "bench_chunks")
    if not os.access(exe, os.X_OK):
        return None
    args = [exe, "--table"] + ([os.path.join(ROOT, "data", "engine.nhdr")] if cfg.quick else [])
    note("bench_chunks --table")
    return scrub(run(args, timeout=1200).rstrip())


def residual_volumes(cfg):
    """(name, folder) of the volumes the residual section measures."""
    volumes = [("engine", os.path.join(ROOT, "data"))]
    shared = os.path.join(SHARED, "data")
    if not cfg.quick:
        volumes += [(n, shared) for n in ("foot", "cthead")
                    if os.path.exists(os.path.join(shared, n + ".nhdr"))]
    return volumes


def run_residual(cfg, work):
    exe = os.path.join(cfg.build, "bench", "bench_residual_bytes")
    if not os.access(exe, os.X_OK):
        return None
    parts = []
    for name, data in residual_volumes(cfg):
        note("bench_residual_bytes --volume " + name)
        out = run([exe, "--data", data, "--volume", name, "--cache",
                   os.path.join(work, "residual-cache-" + name)], timeout=1800)
        parts.append("%s\n%s" % (name, scrub(out.rstrip())))
    args = [sys.executable, os.path.join(ROOT, "bench", "stream_bench.py"), "--build", cfg.build,
            "--rates", "1", "--seconds", "3", "--residual", "2"]
    note("bench/stream_bench.py " + " ".join(args[4:]))
    rows = [m.groupdict() for m in map(STREAM_LINE.match, run(args, timeout=900).splitlines())
            if m]
    if rows:
        parts.append("engine K = 2 at 1 Mbit/s: first image after %s ms (limit %s)" % (
            rows[0]["first"], rows[0]["limit"]))
    return "\n\n".join(parts)


# ---- The stream through a throttled link ----------------------------------------------------

STREAM_LINE = re.compile(
    r"^\s*(?P<rate>[0-9.]+) Mbit/s\s+frames\s+(?P<frames>\d+)\s+interval (?P<median>[0-9]+) "
    r"\[(?P<p10>[0-9]+)\.\.(?P<p90>[0-9]+)\] ms \(target (?P<target>[0-9.]+)\)\s+first frame "
    r"(?P<first>[0-9]+) ms \(limit (?P<limit>[0-9]+)\)\s+bytes (?P<bytes>\d+) \(needed "
    r"(?P<needed>\d+), (?P<excess>[-+]\d+)\)\s+goodput (?P<goodput>[0-9.]+) Mbit/s")


def run_stream(cfg):
    args = [sys.executable, os.path.join(ROOT, "bench", "stream_bench.py"), "--build", cfg.build]
    if cfg.quick:
        args += ["--rates", "1,10", "--seconds", "3"]
    note("bench/stream_bench.py " + " ".join(args[4:]))
    out = run(args, timeout=900)
    rows = [m.groupdict() for m in map(STREAM_LINE.match, out.splitlines()) if m]
    return {"setup": out.splitlines()[0] if out else "", "rows": rows}


# ---- The image endpoint under wrk -----------------------------------------------------------

def wait_for_image(url, seconds=300):
    """Asks for url until it is served (200): the first image waits for its cloud
    (503), and nginx answers 502 while a replica it tried is down."""
    deadline = time.time() + seconds
    while time.time() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=60) as r:
                if r.status == 200:
                    return
        except urllib.error.HTTPError as e:
            if e.code not in (502, 503):
                raise
        time.sleep(1)
    raise RuntimeError("no image from %s within %d s" % (url, seconds))


class Server:
    """mcvr-server serve on a free loopback port, for the HTTP figures. wrk is
    one client address: without --client-rate 0 the server's share for one
    client (50 requests a second) would answer most requests with 429."""

    def __init__(self, cfg, cache, name, extra=()):
        self.log = open(os.path.join(cache, name + ".log"), "w+")
        self.proc = subprocess.Popen(
            [cfg.server, "serve", "--data", os.path.join(ROOT, "data"), "--cache", cache,
             "--port", "0", "--threads", "2", "--render-queue", "32", "--client-rate", "0",
             *extra], stderr=self.log)
        self.port = None
        for _ in range(400):
            self.log.seek(0)
            port = re.search(r'"event":"listening".*"port":(\d+)', self.log.read())
            if port:
                self.port = int(port.group(1))
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        self.stop()
        raise RuntimeError("the server did not start; its log is " + self.log.name)

    def url(self, path):
        return "http://127.0.0.1:%d%s" % (self.port, path)

    def wait_for(self, path, seconds=300):
        wait_for_image(self.url(path), seconds)

    def metrics(self):
        with urllib.request.urlopen(self.url("/metrics"), timeout=10) as r:
            return dict(re.findall(r"^(mcvr_render_seconds_(?:sum|count)) (\S+)$",
                                   r.read().decode(), re.M))

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=30)


RENDER = "/api/v1/volumes/engine/render?width=256&height=256&samples=auto"


def parse_wrk(out):
    def latency_ms(label):
        m = re.search(r"^\s*%s%%\s+([0-9.]+)(us|ms|s)\b" % label, out, re.M)
        return float(m.group(1)) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[m.group(2)] if m else None
    rate = re.search(r"^Requests/sec:\s+([0-9.]+)", out, re.M)
    total = re.search(r"^\s*(\d+) requests in", out, re.M)
    refused = re.search(r"^\s*Non-2xx or 3xx responses:\s+(\d+)", out, re.M)
    # Only the answered requests count: a refusal is not an image.
    share = 1.0 - int(refused.group(1)) / int(total.group(1)) if refused and total else 1.0
    return {"requests_s": float(rate.group(1)) * share if rate else None,
            "refused": int(refused.group(1)) if refused else 0,
            "p50_ms": latency_ms("50"), "p99_ms": latency_ms("99")}


def wrk(seconds, url, threads=2, connections=16, script=None):
    cmd = ["wrk", "-t%d" % threads, "-c%d" % connections, "-d%ds" % seconds, "--latency"]
    return cmd + (["-s", script] if script else []) + [url]


def run_http(cfg, work):
    if not shutil.which("wrk"):
        return {"absent": "wrk is not installed (scripts/install-deps.sh installs it)"}
    cache = os.path.join(work, "http-cache")
    os.makedirs(cache, exist_ok=True)
    server = Server(cfg, cache, "cached")
    try:
        note("wrk: one URL, served from the image cache")
        server.wait_for(RENDER + "&azimuth=30")
        cached = parse_wrk(run(wrk(cfg.wrk_seconds, server.url(RENDER + "&azimuth=30"))))
    finally:
        server.stop()
    distinct, healthz, mean_ms = run_distinct(cfg, cache, "distinct", RENDER)
    # The same views drawn from the cloud residual=auto chooses.
    residual, _, residual_ms = run_distinct(cfg, cache, "distinct-residual",
                                            RENDER + "&residual=auto")
    residual["render_mean_ms"] = residual_ms
    return {"cached": cached, "distinct": distinct, "healthz": healthz,
            "render_mean_ms": mean_ms, "residual": residual}


def run_distinct(cfg, cache, name, render):
    """wrk with a new view each request against a fresh server (its image
    cache empty) on `cache`, /healthz beside: both results and the mean
    render time in ms."""
    server = Server(cfg, cache, name)
    try:
        note("wrk: a new view each request, with /healthz beside (%s)" % name)
        server.wait_for(render + "&azimuth=0.5")
        before = server.metrics()
        health = subprocess.Popen(wrk(cfg.wrk_seconds, server.url("/healthz"), 1, 1),
                                  stdout=subprocess.PIPE, text=True)
        lua = os.path.join(ROOT, "bench", "http", "render_distinct_views.lua")
        distinct = parse_wrk(run(wrk(cfg.wrk_seconds, server.url(render), script=lua)))
        healthz = parse_wrk(health.communicate(timeout=120)[0])
        after = server.metrics()
    finally:
        server.stop()
    renders = float(after["mcvr_render_seconds_count"]) - float(before["mcvr_render_seconds_count"])
    spent = float(after["mcvr_render_seconds_sum"]) - float(before["mcvr_render_seconds_sum"])
    return distinct, healthz, 1000 * spent / renders if renders else None


# ---- Replicas behind nginx ---------------------------------------------------------------------

NGINX = "/usr/sbin/nginx"
REPLICA_OPTIONS = ("--client-connections", "0", "--allow-host", "mcvr")  # as compose.yaml


def replace_one(text, old, new):
    if text.count(old) != 1:
        raise RuntimeError("docker/nginx.conf: expected one '%s'" % old)
    return text.replace(old, new)


def nginx_config(folder, listen, ports):
    """docker/nginx.conf on loopback in front of `ports`, as tests/server/nginx_fixture.h
    runs it, without nginx's per-client shares: wrk is one client address."""
    with open(os.path.join(ROOT, "docker", "nginx.conf")) as f:
        conf = f.read()
    line = "server server:8080 max_fails=1 fail_timeout=10s;"
    conf = replace_one(conf, line, "\n    ".join(
        line.replace("server:8080", "127.0.0.1:%d" % p) for p in ports))
    conf = replace_one(conf, "listen 8080;", "listen 127.0.0.1:%d;" % listen)
    conf = replace_one(conf, "/var/cache/nginx/clouds", folder + "/cache")
    conf = replace_one(conf, "limit_conn client_connections 32;", "")
    conf = replace_one(conf, "limit_req zone=client_requests burst=100 nodelay;", "")
    conf = replace_one(conf, "events { worker_connections 1024; }",
                       "daemon off;\nmaster_process off;\npid %s/nginx.pid;\nerror_log "
                       "%s/error.log;\nevents { worker_connections 1024; }" % (folder, folder))
    paths = "".join("  %s_temp_path %s/%s;\n" % (k, folder, k)
                    for k in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
    return replace_one(conf, "\nhttp {\n", "\nhttp {\n  access_log off;\n" + paths)


def free_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Nginx:
    def __init__(self, folder, ports):
        os.makedirs(folder, exist_ok=True)
        self.port = free_port()
        conf = os.path.join(folder, "nginx.conf")
        with open(conf, "w") as f:
            f.write(nginx_config(folder, self.port, ports))
        self.proc = subprocess.Popen([NGINX, "-p", folder, "-e", folder + "/error.log", "-c",
                                      conf], stderr=subprocess.DEVNULL)
        for _ in range(200):
            try:
                with urllib.request.urlopen(self.url("/healthz"), timeout=5):
                    return
            except OSError:
                time.sleep(0.05)
        self.stop()
        raise RuntimeError("nginx did not start; see %s/error.log" % folder)

    def url(self, path):
        return "http://127.0.0.1:%d%s" % (self.port, path)

    def stop(self):
        self.proc.send_signal(3)  # SIGQUIT: graceful
        self.proc.wait(timeout=30)


@contextlib.contextmanager
def behind_nginx(cfg, work, name, count):
    """`count` replicas over one cache folder of their own behind nginx: (replicas, nginx)."""
    cache = os.path.join(work, name)
    os.makedirs(cache, exist_ok=True)
    replicas = []
    try:
        for i in range(count):
            replicas.append(Server(cfg, cache, "replica-%d" % i, REPLICA_OPTIONS))
        nginx = Nginx(os.path.join(cache, "nginx"), [r.port for r in replicas])
        try:
            yield replicas, nginx
        finally:
            nginx.stop()
    finally:
        for r in replicas:
            if r.proc.poll() is None:
                r.stop()


def distinct_renders(cfg, nginx):
    lua = os.path.join(ROOT, "bench", "http", "render_distinct_views.lua")
    return parse_wrk(run(wrk(cfg.wrk_seconds, nginx.url(RENDER), script=lua)))


def stream_clients(cfg, nginx, work, name, clients, kill=None):
    """`clients` views of the engine's default cloud at once through nginx: their
    wall time, bytes and reconnects; with `kill`, the first replica seen
    streaming is killed (SIGKILL) at once."""
    exe = os.path.join(cfg.build, "client", "mcvr-client")
    url = nginx.url("/api/v1/volumes/engine")
    start = time.time()
    procs = [subprocess.Popen([exe, "view", url, "--size", "256x256", "--samples", "16M",
                               "--residual", "0", "--out", os.path.join(work, "%s-%d" % (name, i))],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for i in range(clients)]
    killed = kill(procs) if kill else None
    for p in procs:
        if p.wait(timeout=600) != 0:
            raise RuntimeError("mcvr-client view failed (%s)" % name)
    seconds = time.time() - start
    sessions = []
    for i in range(clients):
        with open(os.path.join(work, "%s-%d" % (name, i), "session.json")) as f:
            sessions.append(json.load(f))
    total = sum(s["bytes"] for s in sessions)
    return {"seconds": seconds, "mb_s": total / seconds / 1e6,
            "slowest_s": max(s["seconds"] for s in sessions),
            "reconnects": sum(s["reconnects"] for s in sessions), "killed": killed}


def kill_streaming(replicas):
    def kill(procs):
        deadline = time.time() + 120
        while time.time() < deadline and any(p.poll() is None for p in procs):
            for r in replicas:
                with open(r.log.name) as f:  # the replica's own offset is left alone
                    text = f.read()
                if text.count('"event":"stream_start"') > text.count('"event":"stream_done"'):
                    r.proc.kill()
                    r.proc.wait()
                    return True
            time.sleep(0.01)
        return False
    return kill


def run_replicas(cfg, work):
    if not os.access(NGINX, os.X_OK) or not shutil.which("wrk"):
        return {"absent": "nginx or wrk is not installed (scripts/install-deps.sh installs them)"}
    rows = []
    for count in (1, 3):
        rows.append(measure_replicas(cfg, work, count))
    rows.append(measure_killed(cfg, work))
    return {"rows": rows}


def measure_replicas(cfg, work, count):
    with behind_nginx(cfg, work, "replicas-%d" % count, count) as (_, nginx):
        note("replicas: %d behind nginx, a new view each request" % count)
        for i in range(count):  # each replica has the render cloud in memory
            wait_for_image(nginx.url(RENDER + "&azimuth=%d.25" % i))
        renders = distinct_renders(cfg, nginx)
        note("replicas: %d behind nginx, three clients streaming at once" % count)
        stream_clients(cfg, nginx, work, "warm-%d" % count, 1)
        streams = stream_clients(cfg, nginx, work, "streams-%d" % count, 3)
    return {"replicas": count, "renders": renders, "streams": streams}


def measure_killed(cfg, work):
    with behind_nginx(cfg, work, "replicas-killed", 3) as (replicas, nginx):
        note("replicas: 3 behind nginx, the one streaming killed")
        stream_clients(cfg, nginx, work, "warm-killed", 1)
        streams = stream_clients(cfg, nginx, work, "streams-killed", 3, kill_streaming(replicas))
        wait_for_image(nginx.url(RENDER + "&azimuth=0.75"))
        renders = distinct_renders(cfg, nginx)
    return {"replicas": "3, one killed", "renders": renders, "streams": streams}


WINDOWS = ("40,200", "60,220", "30,150", "80,250", "50,180", "20,120", "70,240")


def job_seconds(log, window):
    """The build time the server logged for the cloud of `window`."""
    log.seek(0)
    for line in log:
        if '"job_done"' in line and '{\\"window\\":[%s.0,%s.0]}' % tuple(window.split(",")) in line:
            return json.loads(line)["seconds"]
    return None


def run_remap(cfg, work):
    rows = []
    for memory in ("1024", "0"):
        cache = os.path.join(work, "remap-cache-" + memory)
        os.makedirs(cache, exist_ok=True)
        server = Server(cfg, cache, "remap", ["--volume-memory-mb", memory])
        try:
            note("new windows, --volume-memory-mb %s" % memory)
            server.wait_for(RENDER)  # the default cloud: the volume is read once
            builds, images = [], []
            for window in WINDOWS[:4 if cfg.quick else len(WINDOWS)]:
                start = time.time()
                server.wait_for(RENDER + "&window=" + window)
                images.append(time.time() - start)
                builds.append(job_seconds(server.log, window))
        finally:
            server.stop()
        rows.append({"memory_mb": int(memory), "windows": len(images),
                     "build_s": median([b for b in builds if b is not None]),
                     "image_s": median(images)})
    return {"rows": rows}


# ---- A CT in Hounsfield units against plastimatch -------------------------------------------

HU_VOLUME = os.path.join(SHARED, "data", "cthead.nhdr")
HU_OPTIONS = ["--rescale", "1,-1024", "--density", "hu"]


def run_hu(cfg, work):
    if not os.path.exists(HU_VOLUME):
        note("no %s: the Hounsfield-unit comparison is left out" % HU_VOLUME)
        return None
    out = os.path.join(work, "hu")
    note("eval %s %s" % (HU_VOLUME, " ".join(HU_OPTIONS)))
    run([cfg.server, "eval", HU_VOLUME, *HU_OPTIONS, "--methods", "mc,qmc,raycast,plastimatch",
         "--samples", "1M,4M,16M", "--steps", "0.5", "--size", "256x256", "--repeat", "1",
         "--no-plot", "--out", out], timeout=1800)
    with open(os.path.join(out, "results.csv")) as f:
        return {"rows": list(csv.DictReader(f)), "plastimatch": shutil.which("plastimatch")}


def hu_section(h):
    if h is None:
        return None
    body = [(x["method"], x["parameter"], x["samples"] or "—", x["view"],
             "%.3f" % float(x["rms_gray"]),
             fmt(float(x["predicted_rms_gray"]) if x["predicted_rms_gray"] else None, "%.3f"))
            for x in h["rows"]]
    text = ("## A CT in Hounsfield units against plastimatch\n\n`mcvr-server eval "
            "../shared/data/cthead.nhdr %s --methods mc,qmc,raycast,plastimatch --samples "
            "1M,4M,16M --steps 0.5 --size 256x256`: the CT head's values are CT numbers (air near 25, soft tissue "
            "near 1024), so `--rescale 1,-1024` gives Hounsfield units and `--density hu` "
            "plastimatch's attenuation. The reference is the exact image of that attenuation; "
            "`plastimatch drr` is handed the Hounsfield units and maps them itself "
            "(`-P preprocess`), so its error here is that of its projection and its mapping "
            "together. Ray casting and plastimatch cast one ray a pixel, which aliases where "
            "the view runs along the voxel rows (azimuth 0, elevation 0). RMS errors in gray "
            "levels of Eq. 15:\n\n" % " ".join(HU_OPTIONS))
    text += table(("method", "parameter", "samples", "view", "RMS gray", "predicted"), body)
    if not h["plastimatch"]:
        text += "\n\nplastimatch was not installed: its rows are missing."
    return text


# ---- Figures the tests print ----------------------------------------------------------------

TEST_FIGURES = (
    ("stability", ["-L", "stability"]),
    ("accuracy", ["-R", "SphereNormals|PrecisionHolds|LargeVolume"]),
)
GTEST_NOISE = re.compile(r"^(\[|Test command|Working Directory|Environment variables|Test timeout"
                         r"|Note: Google Test|Running main|$)")


def run_large(cfg, work):
    """The uint16 phantom at cfg.large_size and the signed float32 field at cfg.field_size."""
    runs = {}
    for kind, size in (("uint16", cfg.large_size), ("float32", cfg.field_size)):
        out = os.path.join(work, "large_volume_%s.json" % kind)
        run([sys.executable, os.path.join(ROOT, "bench", "large_volume.py"), "--build", cfg.build,
             "--size", str(size), "--type", kind, "--json", out], timeout=3600)
        with open(out) as f:
            runs[kind] = json.load(f)
    return runs


def large_rows(r):
    gib = 2 ** 30
    what = ("%d³ uint16 ball phantom" % r["size"] if r["type"] == "uint16" else
            "%d³ float32 signed field (density − 0.5), `%s`" % (r["size"], r["density"]))
    return [
        ("volume", "%s, %.2f GiB" % (what, r["file_bytes"] / gib)),
        ("disk", "%.0f MB/s sequential read of the cold file" % r["disk_mb_s"]),
        ("preprocessing", "%.1f s; %.2f GiB read from storage, %.0f MB/s"
         % (r["build_seconds"], r["read_bytes"] / gib, r["build_read_mb_s"])),
        ("first image", "%.2f s after the client started" % r["first_frame_seconds"]),
        ("server memory", "%.2f GiB peak resident; the cloud file %.2f GiB"
         % (r["peak_rss_bytes"] / gib, r["cloud_bytes"] / gib)),
        ("stream", "%d samples, %.1f MB" % (r["samples"], r["stream_bytes"] / 1e6)),
        ("error", "%.3f gray RMS against the closed form; %.3f estimated"
         % (r["measured_rms_gray"], r["estimated_rms_gray"])),
    ]


def large_section(runs):
    if runs is None:
        return None
    parts = ["## A large volume end to end\n\n`bench/large_volume.py`: the ball phantom "
             "(`core/reference/ball_phantom.h`) written to disk, evicted from the page cache, "
             "then `mcvr-server serve` on its folder and `mcvr-client view` at 512², azimuth "
             "30°, elevation 20°, until the client's stopping rule on the server's default "
             "cloud: as uint16 densities, and as a signed float32 field that only the client's "
             "density window maps back to the densities (`--type float32`)."]
    for r in runs.values():
        checks = [(t["name"], "%.3f" % t["value"], t["target"], "met" if t["met"] else "missed")
                  for t in r["targets"]]
        parts.append(table(("what", "this run"), large_rows(r)) + "\n\n" +
                     table(("target", "measured", "target", ""), checks))
    return "\n\n".join(parts)


def printed_figures(out):
    """What each test printed beside Google Test's own lines, by test name."""
    names = dict(re.findall(r"Test\s+#(\d+): (\S+) \.+", out))
    printed = {}
    for number, text in re.findall(r"^(\d+): (.*)$", out, re.M):
        text = text.strip()
        if text.startswith("[stability]"):
            text = text[len("[stability]"):].strip()
        elif GTEST_NOISE.match(text):
            continue
        printed.setdefault(names.get(number, "test " + number), []).append(scrub(text))
    return printed


def run_tests(cfg):
    figures = {}
    for name, select in TEST_FIGURES:
        note("ctest %s -V" % " ".join(select))
        out = run(["ctest", "--test-dir", cfg.build, "-V", "-j2"] + select, timeout=900,
                  check=False)
        passed = re.search(r"\d+% tests passed, \d+ tests? failed out of \d+", out)
        figures[name] = {"printed": printed_figures(out),
                         "summary": passed.group(0) if passed else "no tests ran"}
    return figures


# ---- The headline table ---------------------------------------------------------------------

def fmt(value, pattern):
    return pattern % value if value is not None else None


def gbench_get(results, prefix):
    return next((b for name, b in sorted((results or {}).items()) if name.startswith(prefix)),
                None)


def ratio_to(value, anchor, what):
    """The rate against the anchor's, which a renderer should reach 0.7 of."""
    if value is None or anchor is None:
        return None
    return "%.2f × the anchor's %s (%.1f Hz; target ≥ 0.7 ×)" % (value / anchor, what, anchor)


def xray_rows(r):
    rows = []
    anchor = anchor_hz(r.get("anchors"), "b xray u16")
    for method, label in (("mc", "Monte Carlo"), ("qmc", "quasi-Monte Carlo")):
        b = bench_row(r.get("bench"), "engine", method) or {}
        own = fmt(b.get("render_to_baseline"), "%.2f × its own bare loop in the same process")
        rows.append(("X-ray rendering of the engine's 16M %s samples at 512²" % label,
                     fmt(b.get("render_hz"), "%.1f Hz"),
                     "; ".join(filter(None, (own, ratio_to(b.get("render_hz"), anchor,
                                                           "bare X-ray loop")))) or None))
    for method, label, target in (("mc", "Monte Carlo", "0.2"),
                                  ("qmc", "quasi-Monte Carlo", "0.3")):
        b = bench_row(r.get("bench"), "engine", method) or {}
        rows.append(("%s preprocessing of the engine, 16M samples, in memory" % label,
                     fmt(b.get("preprocess_s"), "%.3f s"), "target < %s s" % target))
    return rows


def shaded_row(r):
    shaded = (r.get("shaded") or {}).get("shaded", {}).get("median_s")
    anchor = anchor_hz(r.get("anchors"), "d shaded u16+oct")
    return ("shaded rendering (`render --mode shaded`), 16M samples with normals, 512²",
            fmt(shaded, "%.3f s") and "%.3f s (%.1f Hz)" % (shaded, 1 / shaded),
            ratio_to(1 / shaded if shaded else None, anchor, "bare shaded loop"))


def set_rows(r):
    b = bench_row(r.get("bench"), "engine", "mc") or {}
    decode = gbench_get(r.get("gbench"), "BM_DecodeBatches/chunk:65536/threads:1")
    return [
        ("set-coded chunks of the engine (1/4 voxel, 64K samples a chunk)",
         fmt(b.get("set_bytes_per_sample"), "%.2f bytes a sample"),
         "6 bytes as 16-bit positions"),
        ("decoding set-coded chunks straight into the image, 16M samples at 512²",
         fmt(b.get("set_to_render"), "%.2f × the render of 16-bit positions"), "target ≤ 1 ×"),
        ("set-coded decoding, one thread (64K-sample chunks, CPU time)",
         fmt(decode and decode.get("items_per_second", 0) / 1e6, "%.0fM samples/s"), None),
    ]


def stream_rows(r):
    rows = {row["rate"]: row for row in (r.get("stream") or {}).get("rows", [])}
    slow, fast = rows.get("1"), rows.get("100")
    return [
        ("stream at 1 Mbit/s (10 ms latency): frame interval, median [10th..90th]",
         slow and "%s [%s..%s] ms" % (slow["median"], slow["p10"], slow["p90"]),
         slow and "target %s ms; first frame %s ms (limit %s)" % (
             slow["target"], slow["first"], slow["limit"])),
        ("stream at 100 Mbit/s: goodput",
         fast and "%s Mbit/s" % fast["goodput"],
         fast and "%s bytes sent beyond what the stopping rule needed" % fast["excess"]),
    ]


def http_rows(r):
    h = r.get("http") or {}
    cached, distinct, health = h.get("cached", {}), h.get("distinct", {}), h.get("healthz", {})
    return [
        ("256² images over HTTP, one URL (image cache), 16 connections",
         fmt(cached.get("requests_s"), "%.0f requests/s"),
         fmt(cached.get("p99_ms"), "p99 %.1f ms")),
        ("256² images over HTTP, a new view each request (16M samples each)",
         fmt(distinct.get("requests_s"), "%.1f requests/s"),
         fmt(h.get("render_mean_ms"), "%.0f ms a render, two at once")),
        ("the same from the residual cloud (`residual=auto`)",
         fmt(h.get("residual", {}).get("requests_s"), "%.1f requests/s"),
         fmt(h.get("residual", {}).get("render_mean_ms"), "%.1f ms a render, two at once")),
        ("`/healthz` while every render slot is busy",
         fmt(health.get("p99_ms"), "p99 %.2f ms"),
         fmt(health.get("requests_s"), "%.0f requests/s")),
    ]


def headline(r):
    return xray_rows(r) + [shaded_row(r)] + set_rows(r) + stream_rows(r) + http_rows(r)


def headline_table(rows):
    lines = ["| figure | this run | against |", "|---|---|---|"]
    for figure, value, against in rows:
        lines.append("| %s | %s | %s |" % (figure, value or "not measured", against or "—"))
    return "\n".join(lines)


# ---- docs/benchmarks.md ---------------------------------------------------------------------

def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join("—" if c is None else str(c) for c in row) + " |")
    return "\n".join(lines)


def run_section(r, cfg):
    m, t = r["machine"], r["tree"]
    rows = [
        ("date", r["date"]), ("duration", "%.0f s" % r["seconds"]),
        ("command", "`%s`" % scrub(" ".join(["python3 bench/write_benchmarks.py"] + cfg.argv))),
        ("processor", "%s, %d logical CPUs (%s)" % (m["model"], m["cpus"], m["vector"])),
        ("memory", "%.1f GiB" % m["memory_gib"]),
        ("load average (1, 5, 15 min)",
         "%s before, %s after" % (r["load_before"], r["load_after"])),
        ("kernel", os.uname().release),
        ("commit", "%s%s" % (t["commit"], " with uncommitted changes" if t["dirty"] else "")),
        ("build", "%s, %s" % (t["build_type"], t["compiler"])),
    ]
    return "## This run\n\n" + table(("what", "this run"), rows)


def anchors_section(a):
    if a is None:
        return None
    if a.get("absent"):
        return ("## Anchors\n\n`../shared/anchors/run.sh` is absent on this machine, so no ratio "
                "to the bare loops was measured in this run.")
    rows = [(x["variant"], x["order"], "%d²" % x["side"], x["threads"], "%.0f" % x["bytes"],
             "%.1f" % x["median_hz"], "%.1f" % x["best_hz"]) for x in a["rows"]]
    return ("## Anchors\n\nThe bare scatter loops of `../shared/anchors/run.sh` over 16M points "
            "of the engine (rates in Hz, whole passes a second):\n\n" +
            table(("variant", "order", "image", "threads", "bytes a point", "median Hz",
                   "best Hz"), rows))


def bench_section(rows, anchors):
    if rows is None:
        return None
    anchor = anchor_hz(anchors, "b xray u16")
    body = [(b["name"], b["method"], b["samples"], "%.3f" % b["preprocess_s"],
             "%.1f" % b["render_hz"], fmt(b.get("baseline_hz"), "%.1f"),
             fmt(b.get("render_to_baseline"), "%.2f"),
             fmt(anchor and b["render_hz"] / anchor, "%.2f"), "%.3f" % b["set_decode_render_s"],
             "%.2f" % b["set_to_render"], "%.2f" % b["set_bytes_per_sample"],
             "%.0f" % b["peak_rss_mib"]) for b in rows]
    return ("## `mcvr-server bench`\n\n`mcvr-server bench VOLUME --method M --json` (16M "
            "samples, 512², azimuth 30°, elevation 20°; medians over its repeats): in-memory "
            "preprocessing, X-ray rendering of the whole cloud, the project's own bare "
            "projection loop on the same points, the anchor's bare X-ray loop, and the same "
            "samples set-coded (1/4 voxel, 64K-sample chunks) decoded straight into the "
            "image.\n\n" +
            table(("volume", "method", "samples", "preprocess s", "render Hz", "bare loop Hz",
                   "render / bare loop", "render / anchor", "set-coded decode + render s",
                   "set-coded / render", "set-coded bytes a sample", "peak RSS MiB"), body))


# (what the ratio says, numerator, denominator, field): speeds are ratios of times inverted.
GBENCH_RATIOS = (
    ("X-ray renderer against the bare loop, 16M at 512² (speed)",
     "BM_BareLoop/512", "BM_AccumulatorAdd/side:512/perspective:0", "real_time"),
    ("shaded renderer against the bare shaded loop, 16M at 512² (speed)",
     "BM_ShadedBareLoop/16777216", "BM_ShadedRender/16777216", "real_time"),
    ("Monte Carlo preprocessing, vector loops against scalar ones (time)",
     "BM_Preprocess/mc/16777216", "BM_Preprocess/mc_scalar/16777216", "real_time"),
    ("quasi-Monte Carlo preprocessing, vector sweeps against scalar ones (time)",
     "BM_Preprocess/qmc/16777216", "BM_Preprocess/qmc_scalar/16777216", "real_time"),
    ("set-coded decode into the image against the render of 16-bit positions, 64K (CPU time)",
     "BM_DecodeIntoImage/chunk:65536", "BM_RenderUnorm16/chunk:65536", "cpu_time"),
    ("set-coded decode into the image against the render of 16-bit positions, 1M (CPU time)",
     "BM_DecodeIntoImage/chunk:1048576", "BM_RenderUnorm16/chunk:65536", "cpu_time"),
    ("decode whole chunks, then render, against the render of 16-bit positions, 64K (CPU time)",
     "BM_DecodeThenRender/chunk:65536", "BM_RenderUnorm16/chunk:65536", "cpu_time"),
)


def gbench_ratios(g):
    rows = []
    for label, numerator, denominator, field in GBENCH_RATIOS:
        a, b = gbench_get(g, numerator), gbench_get(g, denominator)
        if a and b:
            rows.append((label, "%.2f ×" % (a[field] / b[field])))
    return rows


def gbench_section(g):
    if g is None:
        return None
    body = []
    for name, b in sorted(g.items()):
        if name == "missing":
            continue
        items = b.get("items_per_second")
        body.append(("`%s`" % name, "%.2f" % gbench_ms(g, name),
                     "%.2f" % gbench_ms(g, name, "cpu_time"), fmt(items and items / 1e6, "%.1f")))
    text = ("## Google Benchmark programs\n\nMedians of `--benchmark_repetitions` runs of the "
            "programs in `BUILD/bench` (times in ms; items are samples):\n\n" +
            table(("benchmark", "real time", "CPU time", "M items/s"), body))
    ratios = gbench_ratios(g)
    if ratios:
        text += "\n\nRatios of those medians:\n\n" + table(("ratio", "this run"), ratios)
    if g.get("missing"):
        text += "\n\nNot built, so not run: %s." % ", ".join(sorted(set(g["missing"])))
    return text


def shaded_section(s, anchors):
    if s is None:
        return None
    anchor = anchor_hz(anchors, "d shaded u16+oct")
    runs = ", ".join("%.3f" % x for x in s["shaded"]["runs"])
    text = ("## Shaded rendering\n\n`mcvr-server preprocess data/engine.nhdr --samples 16M "
            "--normals --format v1` (%.1f MB), then `mcvr-server render CLOUD --mode shaded "
            "--size 512x512 --azimuth 30 --elevation 20`, %d times: the render time it prints "
            "was %s s, median %.3f s (%.1f Hz)." % (
                s["cloud_mb"], len(s["shaded"]["runs"]), runs, s["shaded"]["median_s"],
                1 / s["shaded"]["median_s"]))
    if anchor:
        text += (" The anchor's bare shaded loop ran at %.1f Hz: the command renders at %.2f × "
                 "its speed." % (anchor, 1 / s["shaded"]["median_s"] / anchor))
    text += (" The X-ray image of the same cloud (`--mode xray`) took %.3f s (median)."
             % s["xray"]["median_s"])
    return text


def chunks_section(text):
    if text is None:
        return None
    return ("## Bytes a sample\n\n`bench_chunks --table`: set-coded chunks against 16-bit "
            "positions, sorted differences as varints (alone and with zstd -19) and the "
            "entropy bound.\n\n```\n%s\n```" % text)


def residual_section(text):
    if text is None:
        return None
    return ("## Bytes to one gray level: residual against plain\n\n`bench_residual_bytes`: each "
            "volume at 512², azimuth 30, elevation 20, streamed by a server on loopback to the "
            "client library; the image's RMS error is measured against the exact reference "
            "after each frame (plain) or at each prefix (residual, whose preview and coarse "
            "frames come first), and the bytes are every frame's, the preview and coarse "
            "frames' included. Last, the time from the `stream` request to the first image "
            "of the engine's residual stream through a 1 Mbit/s link with 10 ms each way "
            "(`bench/stream_bench.py --residual 2`; the limit is a frame interval plus two "
            "round trips).\n\n```\n%s\n```" % text)


def stream_section(s):
    if s is None:
        return None
    body = [("%s Mbit/s" % x["rate"], x["frames"],
             "%s [%s..%s]" % (x["median"], x["p10"], x["p90"]), x["target"],
             "%s (limit %s)" % (x["first"], x["limit"]), x["excess"], x["goodput"])
            for x in s["rows"]]
    return ("## The stream through a throttled link\n\n`python3 bench/stream_bench.py`: the "
            "engine's default cloud streamed to `mcvr-client view` through `throttle-proxy` on "
            "loopback (each direction a token bucket of the rate and 10 ms one-way latency); "
            "its setup: %s.\n\n" % s["setup"].rstrip(".") +
            table(("link", "frames", "frame interval ms, median [10th..90th]", "target ms",
                   "first frame ms", "bytes beyond the stopping rule's", "goodput Mbit/s"), body))


def http_section(h):
    if h is None:
        return None
    if h.get("absent"):
        return "## The image endpoint\n\nNot measured: %s." % h["absent"]
    def row(label, x):
        return (label, fmt(x.get("requests_s"), "%.1f"), fmt(x.get("p50_ms"), "%.2f"),
                fmt(x.get("p99_ms"), "%.2f"))
    body = [row("one URL, served from the image cache", h["cached"]),
            row("a new azimuth each request (`bench/http/render_distinct_views.lua`, fresh "
                "server)", h["distinct"]),
            row("the same, `residual=auto` (coarse projection plus residual samples)",
                h.get("residual", {})),
            row("`/healthz` (`wrk -t1 -c1`) beside those renders", h["healthz"])]
    return ("## The image endpoint\n\n256² `samples=auto` X-ray renders of the engine (its "
            "16M cloud) from `mcvr-server serve --threads 2 --render-queue 32 --client-rate 0`, "
            "under `wrk -t2 "
            "-c16 --latency` on loopback. A render took %s on average (`mcvr_render_seconds`, "
            "two at once); from the residual cloud `residual=auto` chooses, %s.\n\n"
            % (fmt(h.get("render_mean_ms"), "%.0f ms"),
               fmt(h.get("residual", {}).get("render_mean_ms"), "%.1f ms")) +
            table(("requests", "requests/s", "p50 ms", "p99 ms"), body))


def replicas_section(x):
    if x is None:
        return None
    if x.get("absent"):
        return "## Replicas behind nginx\n\nNot measured: %s." % x["absent"]
    body = [(str(row["replicas"]), fmt(row["renders"].get("requests_s"), "%.1f"),
             fmt(row["renders"].get("p50_ms"), "%.0f"), fmt(row["renders"].get("p99_ms"), "%.0f"),
             fmt(row["streams"]["mb_s"], "%.1f"), fmt(row["streams"]["slowest_s"], "%.2f"),
             str(row["streams"]["reconnects"]))
            for row in x["rows"]]
    return ("## Replicas behind nginx\n\n`docker/nginx.conf` on loopback (without its "
            "per-client shares: wrk is one address) in front of `mcvr-server serve` replicas "
            "over one cache folder, with compose.yaml's options. Renders: 256² `samples=auto` "
            "X-ray images of the engine, a new view each request "
            "(`bench/http/render_distinct_views.lua`, `wrk -t2 -c16`). Streams: three "
            "`mcvr-client view` of the engine's default cloud at once (256², 16M samples), "
            "the cloud built beforehand; MB/s is their bytes over the wall time. In the last "
            "row the replica first seen streaming is killed with SIGKILL as its stream "
            "begins, its clients resume through the others, and the renders then run on the "
            "two left. Every process shares the machine's cores, so more replicas add no "
            "CPU: what they buy is surviving the loss of one.\n\n"
            + table(("replicas", "renders/s", "p50 ms", "p99 ms", "streams MB/s",
                     "slowest stream s", "reconnects"), body))


def remap_section(m):
    if m is None:
        return None
    body = [("%d MB" % x["memory_mb"] if x["memory_mb"] else "0 (read from the files)",
             x["windows"], fmt(x["build_s"], "%.2f"), fmt(x["image_s"], "%.2f"))
            for x in m["rows"]]
    return ("## A new window\n\nThe engine through windows it was not seen through before, "
            "one after another, each a new 16M-sample cloud (`window=LOW,HIGH`), from "
            "`mcvr-server serve --threads 2` with the volume's values held in memory "
            "(`--volume-memory-mb`) and without. The build is the server's `job_done` time; "
            "the image is a 256² `samples=auto` render's arrival from the request, which "
            "waits for the build. Targets: the cloud within 0.5 s, the image within 1 s.\n\n"
            + table(("--volume-memory-mb", "windows", "build s, median",
                     "first image s, median"), body))


def tests_section(t):
    if t is None:
        return None
    parts = ["## Figures the tests print\n\nAt the tests' fixed seeds, so they change only "
             "when the code does. `ctest -L stability -V` and `ctest -R "
             "'SphereNormals|PrecisionHolds|LargeVolume' -V`:"]
    for group in t.values():
        for test, lines in sorted(group["printed"].items()):
            parts.append("- `%s`\n%s" % (test, "\n".join("  - " + l for l in lines)))
        parts.append("(%s)" % group["summary"])
    return "\n\n".join(parts)


def document(r, cfg):
    parts = ["# Benchmarks",
             "Written whole by `python3 bench/write_benchmarks.py` in one run; regenerate it "
             "rather than edit it. The machine may be shared with other work: the load average "
             "says how busy it was, and the ratios to figures of the same run (the anchors, the "
             "bare loops) mean more than the absolute times.",
             run_section(r, cfg),
             "## Headline figures\n\nThe README's table, from this run.\n\n" +
             headline_table(headline(r)),
             anchors_section(r.get("anchors")),
             bench_section(r.get("bench"), r.get("anchors")),
             gbench_section(r.get("gbench")),
             shaded_section(r.get("shaded"), r.get("anchors")),
             chunks_section(r.get("chunks")),
             residual_section(r.get("residual")),
             stream_section(r.get("stream")),
             http_section(r.get("http")),
             replicas_section(r.get("replicas")),
             remap_section(r.get("remap")),
             hu_section(r.get("hu")),
             large_section(r.get("large")),
             tests_section(r.get("tests"))]
    failed = r.get("failed", {})
    if failed:
        parts.append("## Sections that failed\n\n" + "\n".join(
            "- %s: %s" % (k, v.strip().splitlines()[0]) for k, v in failed.items()))
    skipped = [s for s in SECTIONS if s not in cfg.sections]
    if skipped:
        parts.append("Not run this time: %s." % ", ".join(skipped))
    return "\n\n".join(p for p in parts if p) + "\n"


def update_readme(path, rows):
    with open(path) as f:
        text = f.read()
    begin, end = text.find(BEGIN), text.find(END)
    if begin < 0 or end < begin:
        note("%s has no %s ... %s block; left alone" % (path, BEGIN, END))
        return
    new = text[:begin + len(BEGIN)] + "\n" + headline_table(rows) + "\n" + text[end:]
    with open(path + ".part", "w") as f:
        f.write(new)
    os.replace(path + ".part", path)
    note("rewrote the headline table in " + path)


def measure(cfg):
    steps = {"anchors": lambda w: run_anchors(cfg), "bench": lambda w: run_bench(cfg),
             "gbench": lambda w: run_gbench(cfg), "shaded": lambda w: run_shaded(cfg, w),
             "chunks": lambda w: run_chunks_table(cfg), "residual": lambda w: run_residual(cfg, w),
             "stream": lambda w: run_stream(cfg),
             "http": lambda w: run_http(cfg, w), "replicas": lambda w: run_replicas(cfg, w),
             "remap": lambda w: run_remap(cfg, w),
             "hu": lambda w: run_hu(cfg, w),
             "large": lambda w: run_large(cfg, w),
             "tests": lambda w: run_tests(cfg)}
    r = {"failed": {}}
    with tempfile.TemporaryDirectory(prefix="mcvr_benchmarks_") as work:
        for name in SECTIONS:
            if name not in cfg.sections:
                continue
            try:
                r[name] = steps[name](work)
            except (RuntimeError, OSError, ValueError, KeyError, AttributeError,
                    subprocess.TimeoutExpired) as e:
                note("%s failed: %s" % (name, e))
                r["failed"][name] = str(e) or type(e).__name__
    return r


def options(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    build = os.environ.get("MCVR_BUILD_DIR") or os.path.join(ROOT, "build")
    p.add_argument("--build", default=build, help="the build folder (default: build/ of this tree)")
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "benchmarks.md"))
    p.add_argument("--quick", action="store_true", help="the engine only, fewer repetitions")
    p.add_argument("--only", default="", help="comma-separated sections: " + ",".join(SECTIONS))
    p.add_argument("--skip", default="", help="comma-separated sections to leave out")
    p.add_argument("--repetitions", type=int, default=0, help="Google Benchmark repetitions")
    p.add_argument("--no-readme", action="store_true", help="leave README.md's table alone")
    cfg = p.parse_args(argv)
    chosen = [s for s in cfg.only.split(",") if s] or list(SECTIONS)
    skipped = [s for s in cfg.skip.split(",") if s]
    unknown = [s for s in chosen + skipped if s not in SECTIONS]
    if unknown:
        p.error("unknown section %s; the sections are %s"
                % (", ".join(unknown), ",".join(SECTIONS)))
    cfg.sections = [s for s in chosen if s not in skipped]
    cfg.argv = argv
    cfg.build = os.path.abspath(cfg.build)
    cfg.server = os.path.join(cfg.build, "server", "mcvr-server")
    if not os.access(cfg.server, os.X_OK):
        p.error("%s is not built: run scripts/build.sh, or pass --build DIR" % cfg.server)
    quick = cfg.quick
    cfg.repetitions = cfg.repetitions or (3 if quick else 5)
    cfg.anchor_reps = 3 if quick else 5
    cfg.bench_repeat, cfg.shared_repeat = (5, 5) if quick else (15, 5)
    cfg.render_repeat = 3 if quick else 7
    cfg.wrk_seconds = 5 if quick else 10
    cfg.large_size = 512 if quick else 2048
    cfg.field_size = 256 if quick else 1024
    return cfg


def main(argv):
    cfg = options(argv)
    start = time.time()
    r = {"date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
         "load_before": load_average(), "tree": tree_state(cfg.build),
         "machine": dict(cpu_info(), memory_gib=memory_gib())}
    r.update(measure(cfg))
    r["load_after"], r["seconds"] = load_average(), time.time() - start
    os.makedirs(os.path.dirname(os.path.abspath(cfg.out)), exist_ok=True)
    with open(cfg.out + ".part", "w") as f:
        f.write(document(r, cfg))
    os.replace(cfg.out + ".part", cfg.out)
    note("wrote %s in %.0f s" % (cfg.out, r["seconds"]))
    rows = headline(r)
    complete = all(value for _, value, _ in rows) and not r["failed"]
    if cfg.no_readme or not complete:
        if not cfg.no_readme:
            note("README.md left alone: this run did not measure every headline figure")
        return 1 if r["failed"] else 0
    update_readme(os.path.join(ROOT, "README.md"), rows)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
