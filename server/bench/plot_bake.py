#!/usr/bin/env python3
"""Plots the bake's error against run time from bench_bake's Markdown output (make bench).

Usage: plot_bake.py BENCH_BAKE_OUTPUT.md OUT.png
Two panels (two spheres vs analytic; dense lattice vs S=400): RMSE against bake seconds, log-log,
fixed samples per texel as one series (labelled by S), adaptive sampling as another.
"""
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def tables(text):
    """Yields (title, rows) for each '### title' followed by a Markdown table."""
    for block in re.split(r"^### ", text, flags=re.M)[1:]:
        lines = block.strip().splitlines()
        rows = [[c.strip() for c in l.strip().strip("|").split("|")] for l in lines[1:] if l.startswith("|")]
        yield lines[0], rows[2:]  # skip the header and the separator


def main(source, target):
    text = open(source).read()
    panels = [(t, r) for t, r in tables(text) if t.startswith(("Two spheres", "Dense"))]
    if len(panels) != 2:
        sys.exit(f"{source}: expected the two error-vs-S tables of bench_bake")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, (title, rows) in zip(axes, panels):
        fixed = [(float(r[1]), float(r[4]), r[0]) for r in rows if r[0].isdigit() and float(r[4]) > 0]
        adaptive = [(float(r[1]), float(r[4]), r[0]) for r in rows if r[0].startswith("adaptive")]
        ax.loglog([f[0] for f in fixed], [f[1] for f in fixed], "o-", label="fixed S per texel")
        for seconds, error, s in fixed:
            ax.annotate(f"S={s}", (seconds, error), textcoords="offset points", xytext=(4, 4), fontsize=8)
        if adaptive:
            ax.loglog([a[0] for a in adaptive], [a[1] for a in adaptive], "s--", label="adaptive (16..400)")
        ax.set_title(title.split(" (")[0].split(",")[0], fontsize=10)
        ax.set_xlabel("bake time [s], 2 threads")
        ax.set_ylabel("RMSE")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Vicinity shading bake: error against run time (16x16 texels)", fontsize=11)
    fig.tight_layout()
    fig.savefig(target, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
