#!/usr/bin/env python3
"""Charts of `mcvr-server eval` from its results.csv.

    python3 bench/plot_eval.py DIR/results.csv [--out DIR]

writes, one panel per view:
  error_vs_time.png     RMS error (gray levels of Eq. 15) against render time, log-log:
                        a line per sampler and residual factor K (over M) and for ray
                        casting (over the step), a marker per Siddon, Fourier filter and
                        plastimatch algorithm.
  error_vs_samples.png  RMS error against M for mc, qmc, hybrid and residual, with least-squares
                        slopes of log RMS on log M in the legend, beside reference lines
                        of slope -1/2 (Monte Carlo) and -2/3 (quasi-Monte Carlo, Sec. 6)
                        and the error Monte Carlo theory predicts (Eq. 13).
Needs matplotlib (Debian: python3-matplotlib); draws with the Agg backend.
"""

import argparse
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SAMPLERS = ("mc", "qmc", "hybrid")
LINES = SAMPLERS + ("raycast",)
COLOURS = {
    "mc": "tab:blue",
    "qmc": "tab:orange",
    "hybrid": "tab:green",
    "residual K=2": "tab:cyan",
    "residual K=4": "tab:olive",
    "residual K=8": "tab:pink",
    "raycast": "tab:red",
    "siddon": "tab:purple",
    "fvr": "tab:brown",
    "plastimatch": "tab:gray",
}
MARKERS = {"nearest": "v", "trilinear": "s", "cubic": "D", "lanczos": "*", "exact": "P",
           "uniform": "X", "kernel=box": "o"}


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    required = ["method", "parameter", "samples", "view", "preprocess_s", "render_s",
                "rms_gray", "bias_z"]
    if not rows or list(rows[0].keys())[: len(required)] != required:
        sys.exit(f"{path}: expected the columns {','.join(required)} first")
    for r in rows:
        for key in ("preprocess_s", "render_s", "rms_gray"):
            r[key] = float(r[key])
        r["samples"] = int(r["samples"]) if r["samples"] else None
        r["predicted_rms_gray"] = (float(r["predicted_rms_gray"])
                                   if r.get("predicted_rms_gray") else None)
    return rows


def views_of(rows):
    seen = []
    for r in rows:
        if r["view"] not in seen:
            seen.append(r["view"])
    return seen


def panels(count):
    fig, axes = plt.subplots(1, count, figsize=(6.4 * count, 5.0), squeeze=False)
    return fig, axes[0]


def fitted_slope(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((x - mx) ** 2 for x in lx)
    return sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sxx if sxx > 0 else float("nan")


def finish_error_axes(ax, xlabel, title):
    """Log-log axes of RMS error in gray levels, with the one-gray line."""
    ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("RMS error (gray levels, Eq. 15)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def line_name(r):
    """The line a row belongs to: a sampler, ray casting or a residual factor; None for
    the methods drawn as one marker per parameter."""
    if r["method"] in LINES:
        return r["method"]
    if r["method"] == "residual":
        return f"residual {r['parameter']}"
    return None


def plot_time(ax, rows, view):
    mine = [r for r in rows if r["view"] == view and r["render_s"] > 0 and r["rms_gray"] > 0]
    families = defaultdict(list)
    for r in mine:
        families[line_name(r) or (r["method"], r["parameter"])].append(r)
    for key, group in families.items():
        if isinstance(key, str):
            group.sort(key=lambda r: r["samples"] or 0)
            ax.plot([r["render_s"] for r in group], [r["rms_gray"] for r in group], "o-",
                    color=COLOURS.get(key), label=key, markersize=4)
            if key == "raycast":
                for r in group:
                    ax.annotate(r["parameter"].replace("step=", ""), (r["render_s"], r["rms_gray"]),
                                textcoords="offset points", xytext=(4, 3), fontsize=7,
                                color=COLOURS[key])
        else:
            method, parameter = key
            r = group[0]
            ax.plot([r["render_s"]], [r["rms_gray"]], MARKERS.get(parameter, "o"),
                    color=COLOURS.get(method), markersize=8, label=f"{method} {parameter}")
    finish_error_axes(ax, "render time per image (s, median)",
                      f"error against render time, {view}")


def plot_samples(ax, rows, view):
    mine = [r for r in rows if r["view"] == view and r["rms_gray"] > 0 and r["samples"]
            and (r["method"] in SAMPLERS or r["method"] == "residual")]
    anchor = None
    for method in sorted({line_name(r) for r in mine}, key=lambda m: (m not in SAMPLERS, m)):
        group = sorted((r for r in mine if line_name(r) == method), key=lambda r: r["samples"])
        if len(group) < 2:
            continue
        xs = [r["samples"] for r in group]
        ys = [r["rms_gray"] for r in group]
        slope = fitted_slope(xs, ys)
        ax.plot(xs, ys, "o-", color=COLOURS.get(method),
                label=f"{method} (fitted slope {slope:.2f})")
        if method == "mc":
            anchor = (xs[0], ys[0])
            predicted = [r["predicted_rms_gray"] for r in group]
            if all(p is not None for p in predicted):
                ax.plot(xs, predicted, ":", color=COLOURS[method],
                        label="mc predicted, sqrt(mean p(1-p)/M)")
    if anchor is None and mine:
        first = min(mine, key=lambda r: r["samples"])
        anchor = (first["samples"], first["rms_gray"])
    if anchor is not None:
        xs = sorted({r["samples"] for r in mine})
        for exponent, style in ((-0.5, "--"), (-2.0 / 3.0, "-.")):
            ax.plot(xs, [anchor[1] * (x / anchor[0]) ** exponent for x in xs], style,
                    color="black", linewidth=0.8,
                    label=f"slope {'-1/2' if exponent == -0.5 else '-2/3'}")
    finish_error_axes(ax, "samples M", f"error against samples, {view}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("csv", help="results.csv written by mcvr-server eval")
    parser.add_argument("--out", help="folder for the PNGs (default: the CSV's folder)")
    args = parser.parse_args()
    rows = read_rows(args.csv)
    out = args.out or os.path.dirname(os.path.abspath(args.csv))
    os.makedirs(out, exist_ok=True)
    views = views_of(rows)
    for name, plot in (("error_vs_time.png", plot_time), ("error_vs_samples.png", plot_samples)):
        fig, axes = panels(len(views))
        for ax, view in zip(axes, views):
            plot(ax, rows, view)
        fig.tight_layout()
        path = os.path.join(out, name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
