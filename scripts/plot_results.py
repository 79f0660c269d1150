#!/usr/bin/env python3
"""Draws the paper's figures from a symx results folder (its summary.json).

fig2_success.png: histogram of the models' success rates, one panel per policy
                  (the paper's Fig. 2).
fig3_reward.png:  distribution of the models' mean episode reward per policy
                  (the paper's Fig. 3); model sets other than the first are
                  drawn in another colour (e.g. "Trained Random").
fig4_profile.png: performance profile: the share of models whose success
                  rate is above each threshold, with 95 % bootstrap bands
                  (computed by symx, summary.json's success_profile).
fig5_intervals.png: interval estimates: IQM and mean of the models' success
                  rate per policy, with their bootstrap confidence intervals.

The statistics are read from summary.json, which symx computes in C++; the
script only draws (docs/statistics.md).

Each PNG is written to a temporary file and renamed over its name, so a
reader never sees a half-written figure. Any failure is one line on stderr
(the file and the cause) and exit status 1.

usage: plot_results.py RESULTS_DIR [--quiet]
"""
import json
import os
import sys


class Failure(Exception):
    """One line for the user: what failed and why."""


def save_atomically(fig, path):
    # the temporary name follows symx's NAME.tmp.PID.N pattern, so a killed
    # writer's leftover is cleaned by the next run
    temp = f"{path}.tmp.{os.getpid()}.0"
    try:
        fig.savefig(temp, dpi=110, format="png")
        os.replace(temp, path)
    except OSError as e:
        raise Failure(f"{path}: {e.strerror or e}") from None
    except Exception as e:  # matplotlib's own errors (e.g. out of memory while drawing)
        raise Failure(f"{path}: {type(e).__name__}: {e}") from None
    finally:
        if os.path.exists(temp):
            try:
                os.remove(temp)
            except OSError:
                pass


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        draw(argv[1], "--quiet" in argv)
    except Failure as e:
        print(f"plot_results.py: {e}", file=sys.stderr)
        return 1
    except Exception as e:  # anything else, still in one line
        print(f"plot_results.py: {type(e).__name__}: {e}".replace("\n", " "), file=sys.stderr)
        return 1
    return 0


def draw(folder, quiet):
    path = os.path.join(folder, "summary.json")
    try:
        with open(path) as f:
            summary = json.load(f)
    except OSError as e:
        raise Failure(f"{path}: {e.strerror or e}") from None
    except ValueError as e:
        raise Failure(f"{path}: not valid JSON: {e}") from None

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise Failure(f"python3-matplotlib is not installed ({e})") from None

    groups = summary["groups"]
    sets = []
    for g in groups:
        if g["model_set"] not in sets:
            sets.append(g["model_set"])
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    colour_of = {s: colours[i % len(colours)] for i, s in enumerate(sets)}

    def label(g):
        return g["policy"] if len(sets) == 1 else f'{g["policy"]}\n({g["model_set"]})'

    # Fig. 2: success-rate histograms
    n = len(groups)
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.0 * rows), squeeze=False, sharey=True)
    bins = [i * 10 for i in range(11)]
    for ax, g in zip(axes.flat, groups):
        ax.hist(g["model_success_percent"], bins=bins, color=colour_of[g["model_set"]], edgecolor="black")
        ax.set_title(f'{label(g)}: {g["success_mean_percent"]:.1f} ± {g["success_std_percent"]:.1f} %',
                     fontsize=9)
        ax.set_xlabel("success rate (%)")
        ax.set_xlim(0, 100)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for r in range(rows):
        axes[r][0].set_ylabel("models")
    fig.suptitle(f'Success within 50 mm, {summary["episodes_per_model"]} episodes per model')
    fig.tight_layout()
    save_atomically(fig, os.path.join(folder, "fig2_success.png"))
    plt.close(fig)

    # Fig. 3: distribution of mean reward per model
    fig, ax = plt.subplots(figsize=(max(5.0, 1.2 * n), 5.0))
    data = [g["model_mean_return"] for g in groups]
    parts = ax.violinplot(data, showmedians=True)
    for body, g in zip(parts["bodies"], groups):
        body.set_facecolor(colour_of[g["model_set"]])
        body.set_alpha(0.5)
    for i, g in enumerate(groups, start=1):
        ys = g["model_mean_return"]
        xs = [i + (j % 7 - 3) * 0.02 for j in range(len(ys))]
        ax.scatter(xs, ys, s=6, color=colour_of[g["model_set"]])
    ax.set_xticks(range(1, n + 1))
    ax.set_xticklabels([label(g) for g in groups], fontsize=8, rotation=30, ha="right")
    # the other model sets' medians (e.g. Trained Random) across the plot, for comparison
    for g in groups:
        if g["model_set"] != sets[0] and g["model_mean_return"]:
            ys = sorted(g["model_mean_return"])
            median = ys[len(ys) // 2] if len(ys) % 2 else 0.5 * (ys[len(ys) // 2 - 1] + ys[len(ys) // 2])
            ax.axhline(median, color=colour_of[g["model_set"]], linestyle="--", linewidth=1,
                       label=f'median, {g["model_set"]} {g["policy"]}')
    ax.set_ylabel("mean episode reward per model")
    handles = [plt.Line2D([], [], color=colour_of[s], marker="o", linestyle="", label=s) for s in sets]
    handles += [h for h in ax.get_lines() if h.get_label().startswith("median")]
    ax.legend(handles=handles, title="model set", fontsize=8)
    ax.set_title("Mean reward per model")
    fig.tight_layout()
    save_atomically(fig, os.path.join(folder, "fig3_reward.png"))
    plt.close(fig)
    drawn = ["fig2_success.png", "fig3_reward.png"]
    # summaries written before the statistics existed have no profile or intervals
    if all("success_profile" in g and "success_percent_statistics" in g for g in groups):
        draw_profile(plt, folder, summary, groups, label)
        draw_intervals(plt, folder, summary, groups, label)
        drawn += ["fig4_profile.png", "fig5_intervals.png"]
    if not quiet:
        print(f"wrote {', '.join(os.path.join(folder, d) for d in drawn)}")


def interval_note(summary):
    st = summary.get("statistics", {})
    return (f'{100 * st.get("confidence", 0.95):g} % percentile bootstrap over models, '
            f'{st.get("resamples", "?")} resamples, seed {st.get("seed", "?")}')


def none_as_nan(values):
    return [float("nan") if v is None else v for v in values]


def draw_profile(plt, folder, summary, groups, label):
    """Fig. 4: fraction of models with success above each threshold, CI bands."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, g in enumerate(groups):
        p = g["success_profile"]
        colour = cycle[i % len(cycle)]
        ax.plot(p["threshold_percent"], none_as_nan(p["fraction_above"]), color=colour,
                label=label(g).replace("\n", " "), linewidth=1.5, drawstyle="steps-post")
        ax.fill_between(p["threshold_percent"], none_as_nan(p["ci_low"]), none_as_nan(p["ci_high"]),
                        color=colour, alpha=0.2, linewidth=0, step="post")
    ax.set_xlabel("success rate threshold τ (%)")
    ax.set_ylabel("fraction of models with success > τ")
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=8)
    ax.set_title(f"Performance profile ({interval_note(summary)})", fontsize=9)
    fig.tight_layout()
    save_atomically(fig, os.path.join(folder, "fig4_profile.png"))
    plt.close(fig)


def draw_intervals(plt, folder, summary, groups, label):
    """Fig. 5: IQM and mean success per policy with their intervals (rliable's plot)."""
    n = len(groups)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 0.5 * n + 1.6), sharey=True, squeeze=False)
    ys = list(range(n))[::-1]
    for ax, (key, name) in zip(axes[0], [("iqm", "IQM"), ("mean", "mean")]):
        for y, g in zip(ys, groups):
            st = g["success_percent_statistics"]
            lo, hi = none_as_nan(st[key + "_ci"])
            value = float("nan") if st[key] is None else st[key]
            ax.plot([lo, hi], [y, y], color="tab:blue", linewidth=6, alpha=0.4, solid_capstyle="butt")
            ax.plot([value], [y], marker="|", color="black", markersize=12)
        ax.set_xlabel(f"{name} success rate (%)")
        ax.set_xlim(0, 100)
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].set_yticks(ys)
    axes[0][0].set_yticklabels([label(g).replace("\n", " ") for g in groups], fontsize=8)
    fig.suptitle(f"Interval estimates ({interval_note(summary)})", fontsize=9)
    fig.tight_layout()
    save_atomically(fig, os.path.join(folder, "fig5_intervals.png"))
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
