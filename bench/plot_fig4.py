#!/usr/bin/env python3
"""The paper's Fig. 4 from `mcvr-server eval` runs: RMS error of X-ray (a, b) or shaded
(c, d) images against the number of samples, Monte Carlo in one panel and quasi-Monte
Carlo in the other, a line per volume.

    python3 bench/plot_fig4.py NAME=DIR/results.csv [NAME=DIR/results.csv ...] --out FIG.png
        [--image xray|shaded]

For the shaded panels, run eval with `--mode shaded` (axis views: its reference is
integrated numerically for those only).

Each results.csv should hold mc and qmc rows at several sample counts (for example
`--methods mc,qmc --samples 1M,2M,4M,8M,16M`, the paper's range); a file with several
views contributes one line per view. The paper's own curves are not drawn: their
values did not survive the text extraction of the paper (see docs of Fig. 4 in README).
Needs matplotlib (Debian: python3-matplotlib); draws with the Agg backend.
"""

import argparse
import os
import sys

from matplotlib.ticker import FuncFormatter, LogLocator

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_eval import fitted_slope, plt, read_rows, views_of  # noqa: E402

PANELS = {
    "xray": (("mc", "(a) Monte Carlo, X-ray", -0.5),
             ("qmc", "(b) quasi-Monte Carlo, X-ray", -2.0 / 3.0)),
    "shaded": (("mc", "(c) Monte Carlo, shaded", -0.5),
               ("qmc", "(d) quasi-Monte Carlo, shaded", -2.0 / 3.0)),
}


def series(rows, method, view):
    group = sorted((r for r in rows if r["method"] == method and r["view"] == view
                    and r["rms_gray"] > 0), key=lambda r: r["samples"])
    return [r["samples"] for r in group], [r["rms_gray"] for r in group]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", help="NAME=results.csv, one per volume")
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--image", choices=sorted(PANELS), default="xray",
                        help="which panels: the X-ray pair (a, b) or the shaded pair (c, d)")
    args = parser.parse_args()
    runs = []
    for run in args.runs:
        name, sep, path = run.partition("=")
        if not sep:
            sys.exit(f"{run}: expected NAME=results.csv")
        runs.append((name, read_rows(path)))

    fig, axes = plt.subplots(1, 2, figsize=(12.0, 4.8), sharey=True)
    for ax, (method, title, theory) in zip(axes, PANELS[args.image]):
        for name, rows in runs:
            for view in views_of(rows):
                xs, ys = series(rows, method, view)
                if len(xs) < 2:
                    continue
                slope = fitted_slope(xs, ys)
                label = f"{name}, {view} (slope {slope:.2f})"
                line, = ax.plot(xs, ys, "o-", label=label)
                ax.plot(xs, [ys[0] * (x / xs[0]) ** theory for x in xs], ":",
                        color=line.get_color(), linewidth=0.8)
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle="--")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        # Gray levels read better as plain numbers than as powers of ten.
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
        ax.set_xlabel("number of sample points M")
        ax.set_title(f"{title}; dotted: slope {'-1/2' if theory == -0.5 else '-2/3'}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[0].set_ylabel("RMS error (gray levels, Eq. 15)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    plt.close(fig)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
