#!/usr/bin/env python3
"""Draws the learning curves of a set of models trained by `symx train`.

Reads every training log (*.csv, written per model with `log: true`; columns
episodes, steps, mean_return_last100, success_50mm_last100) in MODELS_DIR and
draws learning_curves.png there: the success rate and the mean return of the
last 100 training episodes against environment steps, as the median across
the models with the band between their 25 % and 75 % quantiles. Each model's
curve is interpolated linearly onto the union of the logged steps, only
inside its own range.

The PNG is written to a temporary file and renamed over its name, so a reader
never sees a half-written figure. Any failure is one line on stderr (the file
and the cause) and exit status 1; a usage error, exit status 2.

usage: learning_curves.py MODELS_DIR [--quiet]
"""
import csv
import glob
import math
import os
import sys

# one copy of the failure type and the atomic PNG write: the run figures'
# (plot_results.py sits beside this script, in scripts/ and in share/symx)
from plot_results import Failure, save_atomically

HEADER = ["episodes", "steps", "mean_return_last100", "success_50mm_last100"]
OUTPUT = "learning_curves.png"


def read_log(path):
    """[(steps, success %, return)], in the file's order; Failure if malformed."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise Failure(f"{path}: {e.strerror or e}") from None
    except (UnicodeDecodeError, csv.Error) as e:
        raise Failure(f"{path}: not a CSV file ({e})") from None
    if not rows or rows[0] != HEADER:
        raise Failure(f"{path}: line 1: expected the header {','.join(HEADER)}")
    points = []
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(HEADER):
            raise Failure(f"{path}: line {number}: expected {len(HEADER)} fields, got {len(row)}")
        try:
            steps, ret, success = int(row[1]), float(row[2]), float(row[3])
        except ValueError:
            raise Failure(f"{path}: line {number}: expected an integer and two numbers, got "
                          f"'{','.join(row[1:])}'") from None
        if not (math.isfinite(ret) and 0.0 <= success <= 1.0):
            raise Failure(f"{path}: line {number}: expected a finite return and a success rate in [0, 1]")
        if points and steps <= points[-1][0]:
            raise Failure(f"{path}: line {number}: steps must increase ({steps} after {points[-1][0]})")
        points.append((steps, 100.0 * success, ret))
    return points


def bands(curves, grid, column):
    """Per grid step: (25 %, median, 75 %) across the curves that cover it."""
    import numpy as np
    values = np.full((len(curves), len(grid)), np.nan)
    for i, c in enumerate(curves):
        x = np.array([p[0] for p in c], dtype=float)
        y = np.array([p[column] for p in c], dtype=float)
        inside = (grid >= x[0]) & (grid <= x[-1])
        values[i, inside] = np.interp(grid[inside], x, y)
    return [np.nanpercentile(values, q, axis=0) for q in (25, 50, 75)]


def draw(folder, quiet):
    if not os.path.isdir(folder):
        raise Failure(f"{folder}: not a folder")
    files = sorted(glob.glob(os.path.join(glob.escape(folder), "*.csv")))
    if not files:
        raise Failure(f"{folder}: no training log (*.csv; symx train writes one per model with log: true)")
    curves = [c for c in (read_log(f) for f in files) if c]
    if not curves:
        raise Failure(f"{folder}: the training logs hold no rows yet (a row every 1000 episodes and at the end)")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        raise Failure(f"python3-matplotlib is not installed ({e})") from None

    grid = np.array(sorted({p[0] for c in curves for p in c}), dtype=float)
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6))
    for ax, column, label in ((axes[0], 1, "success (the task's definition), last 100 episodes (%)"),
                              (axes[1], 2, "mean return, last 100 episodes")):
        low, median, high = bands(curves, grid, column)
        ax.fill_between(grid, low, high, color="tab:blue", alpha=0.25, linewidth=0, label="25 % - 75 %")
        ax.plot(grid, median, color="tab:blue", marker="o" if len(grid) < 3 else None, label="median")
        ax.set_xlabel("environment steps per model")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(0, 100)
    axes[0].legend(loc="lower right", fontsize=8)
    name = os.path.basename(os.path.normpath(os.path.abspath(folder)))
    fig.suptitle(f"{name}: {len(curves)} models, median and interquartile band across models")
    fig.tight_layout()
    path = os.path.join(folder, OUTPUT)
    save_atomically(fig, path)
    plt.close(fig)
    if not quiet:
        print(f"wrote {path}")


def main(argv):
    args = [a for a in argv[1:] if a != "--quiet"]
    if len(args) != 1 or args[0].startswith("-"):
        print("learning_curves.py: expected one models folder (usage: learning_curves.py MODELS_DIR [--quiet])",
              file=sys.stderr)
        return 2
    try:
        draw(args[0], "--quiet" in argv)
    except Failure as e:
        print(f"learning_curves.py: {e}", file=sys.stderr)
        return 1
    except Exception as e:  # anything else, still in one line
        print(f"learning_curves.py: {type(e).__name__}: {e}".replace("\n", " "), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
