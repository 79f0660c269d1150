#!/usr/bin/env python3
"""Draws the critic's value landscape that `symx landscape` computed.

symx writes OUT.json (what was swept: task, model, symmetry g, the goal
plane, what stays fixed) and OUT.csv (per goal: x, y, inside, V(o), V(g.o),
gap = V(g.o) - V(o)); this script only draws them, three heat maps side by
side: V(o), V(g.o) on one colour scale, and the gap on a diverging scale
centred on 0, with the goals where the transformed view wins (gap > 0, where
the policy acts on g.o) hatched and outlined. Goals outside the task's goal
set (the reacher's disk) are left blank.

The PNG is 13.5 x 4.4 inches at 110 dpi (1485 x 484 pixels), written to a
temporary file and renamed over OUT.png. Any failure is one line on stderr
and exit status 1.

usage: plot_landscape.py OUT.json OUT.png
"""
import csv
import json
import math
import os
import sys

# the failure type and the atomic PNG write of the run figures
# (plot_results.py sits beside this script, in scripts/ and in share/symx)
from plot_results import Failure, save_atomically

FIGSIZE = (13.5, 4.4)


def read(json_path):
    try:
        with open(json_path, encoding="utf-8") as f:
            meta = json.load(f)
    except OSError as e:
        raise Failure(f"{json_path}: {e.strerror or e}") from None
    except ValueError as e:
        raise Failure(f"{json_path}: not JSON ({e})") from None
    for key in ("grid", "csv", "symmetry", "x_range", "y_range"):
        if key not in meta:
            raise Failure(f"{json_path}: no key '{key}'")
    n = meta["grid"]
    csv_path = os.path.join(os.path.dirname(json_path), meta["csv"])
    rows = []
    try:
        with open(csv_path, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            for row in reader:
                rows.append(row)
    except OSError as e:
        raise Failure(f"{csv_path}: {e.strerror or e}") from None
    if len(rows) != n * n:
        raise Failure(f"{csv_path}: expected {n * n} rows ({n} x {n} goals), got {len(rows)}")
    grids = {k: [[math.nan] * n for _ in range(n)] for k in ("v", "v_g", "gap")}
    try:
        for i, row in enumerate(rows):
            iy, ix = divmod(i, n)
            for k in grids:
                grids[k][iy][ix] = float(row[k])
    except (KeyError, ValueError) as e:
        raise Failure(f"{csv_path}: row {i + 2}: {e}") from None
    return meta, grids


def draw(meta, grids, png_path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
        from matplotlib.colors import TwoSlopeNorm
    except ImportError as e:
        raise Failure(f"python3-matplotlib is not installed ({e})") from None
    v, v_g, gap = (np.ma.masked_invalid(np.array(grids[k])) for k in ("v", "v_g", "gap"))
    if v.count() == 0:
        raise Failure(f"{png_path}: no goal of the grid lies in the task's goal set")
    n = meta["grid"]
    (x0, x1), (y0, y1) = meta["x_range"], meta["y_range"]
    xs = np.linspace(x0, x1, n)
    ys = np.linspace(y0, y1, n)
    # the goals are the cells' centres: the image reaches half a cell beyond them
    hx, hy = (x1 - x0) / (2 * (n - 1)), (y1 - y0) / (2 * (n - 1))
    extent = [x0 - hx, x1 + hx, y0 - hy, y1 + hy]
    g = meta["symmetry"]
    low = float(min(v.min(), v_g.min()))
    high = float(max(v.max(), v_g.max()))
    if high <= low:
        high = low + 1e-6
    bound = float(max(abs(gap.min()), abs(gap.max()), 1e-9))
    fig, axes = plt.subplots(1, 3, figsize=FIGSIZE)
    common = dict(origin="lower", extent=extent, aspect="equal", interpolation="nearest")
    for ax, grid, title in ((axes[0], v, "V(o)"), (axes[1], v_g, f"V(g·o), g = {g}")):
        im = ax.imshow(grid, cmap="viridis", vmin=low, vmax=high, **common)
        ax.set_title(title)
        fig.colorbar(im, ax=ax, shrink=0.8)
    im = axes[2].imshow(gap, cmap="RdBu_r", norm=TwoSlopeNorm(vcenter=0.0, vmin=-bound, vmax=bound), **common)
    fig.colorbar(im, ax=axes[2], shrink=0.8)
    axes[2].set_title("V(g·o) − V(o); hatched: g·o wins")
    wins = np.ma.masked_where(np.ma.getmaskarray(gap), (gap.filled(0.0) > 0).astype(float))
    if wins.max() > 0:
        axes[2].contourf(xs, ys, wins, levels=[0.5, 1.5], colors="none", hatches=["///"])
        if wins.min() < 1:
            axes[2].contour(xs, ys, gap, levels=[0.0], colors="k", linewidths=1.0)
    for ax in axes:
        ax.set_xlabel(meta.get("x_label", "goal x"))
        ax.set_ylabel(meta.get("y_label", "goal y"))
    inside, won = meta.get("cells_inside", v.count()), meta.get("g_wins", int(wins.sum()))
    model = os.path.basename(meta.get("model", ""))
    fig.suptitle(f"{meta.get('task', '')} {model}: {meta.get('fixed', '')}; "
                 f"{g} wins at {won} of {inside} goals")
    fig.subplots_adjust(left=0.065, right=0.98, bottom=0.12, top=0.84, wspace=0.35)
    save_atomically(fig, png_path)
    plt.close(fig)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        meta, grids = read(argv[1])
        draw(meta, grids, argv[2])
    except Failure as e:
        print(f"plot_landscape.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
