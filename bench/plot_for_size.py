#!/usr/bin/env python3
"""What `preprocess --for-size` saves: the bytes of a cloud made for each image size against
a fixed 16M-sample cloud of format v1 (float32 and 16-bit positions), with the RMS error in gray levels
that `render` estimates for each at that size (azimuth 30, elevation 20).

    python3 bench/plot_for_size.py --server build/server/mcvr-server --volume data/engine.nhdr \\
        --out docs/images/for_size_bytes.png [--sizes 32,64,128,256] [--work DIR]

Runs `mcvr-server preprocess` and `render` itself, writes the figures it read to
OUT with the extension .csv beside the chart, and draws with matplotlib (Agg).
"""

import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stdout}{done.stderr}")
    return done.stdout + done.stderr


def number(pattern, text, what):
    m = re.search(pattern, text)
    if not m:
        sys.exit(f"no {what} in:\n{text}")
    return float(m.group(1))


def cloud(server, volume, path, extra):
    out = run([server, "preprocess", volume, "-o", path] + extra)
    return (number(r"file\s+([0-9.]+) MB", out, "file size"),
            int(number(r"samples\s+([0-9]+)", out, "sample count")))


def estimated_error(server, path, size, work):
    out = run([server, "render", path, "--size", f"{size}x{size}", "--azimuth", "30",
               "--elevation", "20", "-o", os.path.join(work, "view.png")])
    return number(r"rms error\s+([0-9.]+) gray", out, "estimated error")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--server", required=True, help="the mcvr-server executable")
    parser.add_argument("--volume", required=True)
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--sizes", default="32,64,128,256")
    parser.add_argument("--work", help="folder for the clouds (default: a temporary one)")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    work = args.work or tempfile.mkdtemp(prefix="for_size_")
    rows = []
    fixed = {}
    for name, extra in (("16M float32", ["--samples", "16M", "--format", "v1", "--float32"]),
                        ("16M 16-bit", ["--samples", "16M", "--format", "v1"])):
        path = os.path.join(work, name.replace(" ", "_") + ".mcpc")
        mb, samples = cloud(args.server, args.volume, path, extra)
        fixed[name] = (path, mb, samples)
    for size in sizes:
        path = os.path.join(work, f"for_{size}.mcpc")
        # The default --samples (16M) caps the count: sizes up to 256² need no more.
        mb, samples = cloud(args.server, args.volume, path, ["--for-size", f"{size}x{size}"])
        rows.append({"cloud": "--for-size", "size": size, "samples": samples, "mb": mb,
                     "rms_gray": estimated_error(args.server, path, size, work)})
        for name, (fpath, fmb, fsamples) in fixed.items():
            rows.append({"cloud": name, "size": size, "samples": fsamples, "mb": fmb,
                         "rms_gray": estimated_error(args.server, fpath, size, work)})
        print(f"{size}x{size}: " + ", ".join(f"{r['cloud']} {r['mb']} MB {r['rms_gray']} gray"
                                             for r in rows if r["size"] == size))

    table = os.path.splitext(args.out)[0] + ".csv"
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(table, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["cloud", "size", "samples", "mb", "rms_gray"])
        writer.writeheader()
        writer.writerows(rows)

    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    for name, style in (("16M float32", "s--"), ("16M 16-bit", "^--"), ("--for-size", "o-")):
        group = [r for r in rows if r["cloud"] == name]
        xs, ys = [r["size"] for r in group], [r["mb"] for r in group]
        label = name if name != "--for-size" else "preprocess --for-size WxW (set-coded)"
        ax.plot(xs, ys, style, label=label)
        for r in group:
            ax.annotate(f"{r['rms_gray']:.2f}", (r["size"], r["mb"]), textcoords="offset points",
                        xytext=(6, -10 if name == "16M 16-bit" else 4), fontsize=8)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(sizes)
    ax.set_xticklabels([f"{s}²" for s in sizes])
    ax.set_xlabel("image the cloud is for (W = H)")
    ax.set_ylabel("cloud file (MB)")
    ax.set_title(f"{os.path.basename(args.volume)}: bytes, and the RMS error (gray levels) render "
                 "estimates", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out} and {table}")


if __name__ == "__main__":
    main()
