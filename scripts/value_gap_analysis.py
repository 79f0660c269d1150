#!/usr/bin/python3
"""Where the critic is right and wrong: for every policy of a results folder
that chooses views by value, paired with the baseline episode for episode.

For each policy: the share of episodes whose return rose / fell against the
same episode (model, index) under the baseline, the mean return difference,
the mean value gap V(chosen view) - V(identity) the critic promised
(episodes.csv's mean_value_gap, per step), and the correlation of the two
across episodes. A weak correlation, or as many episodes falling as rising,
means the critic's preference among views is mostly its own error. The gap is in
the critic's units (discounted, normalised rewards), not in return units.

usage: value_gap_analysis.py RESULTS_DIR [--baseline base]
Any failure is one line on stderr naming the file, exit status 1.
"""
import argparse
import csv
import math
import os
import sys


def main():
    parser = argparse.ArgumentParser(description="value gap against return gain, per policy")
    parser.add_argument("folder")
    parser.add_argument("--baseline", default="base")
    args = parser.parse_args()
    path = os.path.join(args.folder, "episodes.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        base = {(r["model"], r["episode"]): float(r["return"]) for r in rows if r["policy"] == args.baseline}
        if not base:
            raise ValueError(f"no episodes of the baseline policy '{args.baseline}'")
        policies = []
        for r in rows:
            if r["policy"] != args.baseline and r["policy"] not in policies:
                policies.append(r["policy"])
        print("| policy | episodes | return rose | return fell | mean return difference | mean value gap | corr(gap, difference) |")
        print("|---|---|---|---|---|---|---|")
        for policy in policies:
            d, g = [], []
            for r in rows:
                if r["policy"] != policy:
                    continue
                gap = float(r["mean_value_gap"])
                if math.isnan(gap):
                    break  # an averaging policy: no view was chosen
                d.append(float(r["return"]) - base[(r["model"], r["episode"])])
                g.append(gap)
            if not d:
                continue
            n = len(d)
            md, mg = sum(d) / n, sum(g) / n
            sd = math.sqrt(sum((x - md) ** 2 for x in d) / n)
            sg = math.sqrt(sum((x - mg) ** 2 for x in g) / n)
            corr = sum((a - md) * (b - mg) for a, b in zip(d, g)) / n / (sd * sg) if sd > 0 and sg > 0 else float("nan")
            rose = 100.0 * sum(x > 1e-9 for x in d) / n
            fell = 100.0 * sum(x < -1e-9 for x in d) / n
            print(f"| {policy} | {n} | {rose:.1f} % | {fell:.1f} % | {md:+.3f} | {mg:.3f} | {corr:+.3f} |")
    except (OSError, KeyError, ValueError) as e:
        print(f"value_gap_analysis.py: {path}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
