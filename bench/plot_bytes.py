#!/usr/bin/env python3
"""Chart of `mcvr-server eval-bytes` from its bytes.csv.

    python3 bench/plot_bytes.py DIR/bytes.csv [--out DIR]

writes bytes_vs_error.png: the RMS error of the viewer's image (gray levels of
Eq. 15, against the exact image) against the bytes it has received, log-log,
one line per transport; the left panel is one view, the right one an orbit of
views (a cloud's bytes serve every view, a server's images do not).
Needs matplotlib (Debian: python3-matplotlib); draws with the Agg backend.
"""

import argparse
import csv
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "points_float32": ("tab:cyan", ".", "point stream, float32 positions"),
    "points16": ("tab:blue", "o", "point stream, 16-bit positions"),
    "points_set": ("tab:green", "s", "point stream, set-coded (1/4 pixel)"),
    "points_residual": ("tab:olive", "P", "coarse grid + residual point stream, set-coded"),
    "png": ("tab:orange", "^", "server-rendered PNG (one per view)"),
    "png_progressive": ("tab:red", "v", "server-rendered PNG, progressive"),
    "volume": ("tab:purple", "D", "volume (zlib) + local ray cast"),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv")
    parser.add_argument("--out", help="folder for the chart (default: the CSV's)")
    args = parser.parse_args()
    series = defaultdict(list)
    views = set()
    with open(args.csv, newline="") as f:
        for row in csv.DictReader(f):
            n = int(row["views"])
            views.add(n)
            series[(row["transport"], n)].append((int(row["bytes"]), float(row["rms_gray"])))
    panels = sorted(views)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 5), squeeze=False)
    for ax, n in zip(axes[0], panels):
        for transport, (colour, marker, label) in STYLE.items():
            points = series.get((transport, n), [])  # in sample order
            if not points:
                continue
            x, y = zip(*points)
            ax.plot(x, y, marker=marker, color=colour, label=label, markersize=4)
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("bytes received")
        ax.set_ylabel("RMS error (gray levels)")
        ax.set_title("one view" if n == 1 else f"orbit of {n} views")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    out = args.out or os.path.dirname(os.path.abspath(args.csv))
    path = os.path.join(out, "bytes_vs_error.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
