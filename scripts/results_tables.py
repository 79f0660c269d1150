#!/usr/bin/python3
"""Prints the Experiment tables of docs/results.md from a symx results folder.

Every number comes from the folder's summary.json (written by `symx run`), so
the tables in the docs are generated, not typed. Two tables per run:

1. per policy (one row per model set and policy): success % mean +- std over
   models, success % mean and IQM with their bootstrap intervals, mean return
   with its interval, models above 90 %, models whose mean return rose against
   the baseline, models whose success is at least the baseline's, and the share
   of steps the symmetric views won;
2. against the baseline, paired by model: the mean difference of success and
   of return with their intervals, and P(policy > baseline).

Any failure is one line on stderr naming the file, exit status 1; a usage
error is one line, exit status 2. Only the Python standard library is used.

usage: results_tables.py RESULTS_DIR [--format markdown|latex]
"""
import argparse
import json
import math
import os
import sys


class Failure(Exception):
    """One line for the user: the file and what is wrong with it."""


class Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"results_tables.py: {message} (usage: results_tables.py RESULTS_DIR "
              "[--format markdown|latex])", file=sys.stderr)
        sys.exit(2)


def load_summary(folder):
    path = os.path.join(folder, "summary.json")
    try:
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
    except FileNotFoundError:
        raise Failure(f"{path}: no such file (expected a results folder of symx run)") from None
    except OSError as e:
        raise Failure(f"{path}: {e.strerror or e}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise Failure(f"{path}: not valid JSON ({e})") from None
    if not isinstance(summary, dict):
        raise Failure(f"{path}: expected a JSON object")
    return path, summary


def field(obj, key, kind, path, where=""):
    value = obj.get(key) if isinstance(obj, dict) else None
    ok = isinstance(value, kind) and not isinstance(value, bool)
    if kind is float:  # a JSON number; null where symx wrote no number (NaN)
        ok = value is None or (isinstance(value, (int, float)) and not isinstance(value, bool))
    if not ok:
        names = {str: "a string", int: "an integer", float: "a number", list: "a list", dict: "an object"}
        raise Failure(f"{path}: {where}{key}: expected {names[kind]}"
                      + ("" if isinstance(obj, dict) and key in obj else " (missing)"))
    return value


def interval(obj, key, path, where):
    ci = field(obj, key, list, path, where)
    if len(ci) != 2 or not all(isinstance(v, (int, float)) or v is None for v in ci):
        raise Failure(f"{path}: {where}{key}: expected [low, high]")
    return ci


def num(value, signed=False):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:+.2f}" if signed else f"{value:.2f}"


def with_ci(value, ci, signed=False):
    return f"{num(value, signed)} [{num(ci[0], signed)}, {num(ci[1], signed)}]"


def steps_won(group, path, where):
    """Share of steps won by the views other than identity."""
    if field(group, "choose", str, path, where) not in ("value", "q"):  # one view chose each step
        return "averaged"
    labels = field(group, "candidates", list, path, where)
    wins = field(group, "win_fraction", list, path, where)
    if len(labels) != len(wins):
        raise Failure(f"{path}: {where}win_fraction: expected one share per candidate")
    if len(labels) <= 1:
        return "-"
    identity = sum(w for label, w in zip(labels, wins) if label == "identity")
    return f"{100.0 * (1.0 - identity):.1f} %"


def count(value, models):
    return "-" if value is None else f"{value} / {models}"


def tables(folder):
    path, s = load_summary(folder)
    baseline = field(s, "baseline", str, path)
    episodes = field(s, "episodes_per_model", int, path)
    st = field(s, "statistics", dict, path)
    resamples = field(st, "resamples", int, path, "statistics.")
    seed = field(st, "seed", int, path, "statistics.")
    confidence = field(st, "confidence", float, path, "statistics.")
    groups = field(s, "groups", list, path)
    sets = []
    for g in groups:
        if isinstance(g, dict) and isinstance(g.get("model_set"), str) and g["model_set"] not in sets:
            sets.append(g["model_set"])
    several = len(sets) > 1
    level = f"{100 * confidence:g} %"
    base = baseline or "baseline"

    head = (["models"] if several else []) + [
        "policy", "n", "success % mean +- std", f"success % mean [{level} CI]", f"success % IQM [{level} CI]",
        f"mean return [{level} CI]", "above 90 %", f"reward rose vs {base}", f"success >= {base}",
        "steps won by the symmetries"]
    rows = []
    for i, g in enumerate(groups):
        where = f"groups[{i}]."
        if not isinstance(g, dict):
            raise Failure(f"{path}: groups[{i}]: expected an object")
        policy = field(g, "policy", str, path, where)
        models = field(g, "models", int, path, where)
        ss = field(g, "success_percent_statistics", dict, path, where)
        rs = field(g, "return_statistics", dict, path, where)
        at_baseline = policy == baseline
        rows.append(([field(g, "model_set", str, path, where)] if several else []) + [
            policy, str(models),
            f"{num(field(g, 'success_mean_percent', float, path, where))} +- "
            f"{num(field(g, 'success_std_percent', float, path, where))}",
            with_ci(field(ss, "mean", float, path, where + "success_percent_statistics."),
                    interval(ss, "mean_ci", path, where + "success_percent_statistics.")),
            with_ci(field(ss, "iqm", float, path, where + "success_percent_statistics."),
                    interval(ss, "iqm_ci", path, where + "success_percent_statistics.")),
            with_ci(field(rs, "mean", float, path, where + "return_statistics."),
                    interval(rs, "mean_ci", path, where + "return_statistics.")),
            str(field(g, "models_above_90_percent", int, path, where)),
            "-" if at_baseline else count(g.get("models_reward_improved_vs_baseline"), models),
            "-" if at_baseline else count(g.get("models_success_at_least_baseline"), models),
            steps_won(g, path, where)])
    first = (head, rows, f"{episodes} episodes per model; [CI]: {level} percentile bootstrap over models, "
             f"{resamples} resamples, seed {seed}; baseline {base}")

    head2 = (["models"] if several else []) + [
        "policy", "paired models", f"success % {base} -> policy", f"success difference [{level} CI]",
        f"P(success > {base}) [CI]", f"return difference [{level} CI]", f"P(return > {base}) [CI]"]
    rows2 = []
    for i, c in enumerate(field(s, "comparisons", list, path)):
        where = f"comparisons[{i}]."
        cells = []
        for metric in ("success_percent", "return"):
            m = field(c, metric, dict, path, where)
            d = field(m, "difference", dict, path, f"{where}{metric}.")
            cells.append((with_ci(field(d, "mean", float, path, f"{where}{metric}.difference."),
                                  interval(d, "mean_ci", path, f"{where}{metric}.difference."), signed=True),
                          with_ci(field(m, "probability_of_improvement", float, path, f"{where}{metric}."),
                                  interval(m, "probability_of_improvement_ci", path, f"{where}{metric}."))))
        policy = field(c, "policy", str, path, where)
        model_set = field(c, "model_set", str, path, where)
        levels = [g for g in groups if isinstance(g, dict) and g.get("model_set") == model_set]
        mean = {g.get("policy"): g.get("success_mean_percent") for g in levels}
        rows2.append(([model_set] if several else []) + [
            policy, str(field(c, "paired_models", int, path, where)),
            f"{num(mean.get(field(c, 'baseline', str, path, where)))} -> {num(mean.get(policy))}",
            cells[0][0], cells[0][1], cells[1][0], cells[1][1]])
    second = (head2, rows2, f"paired by model file: difference = policy - {base} per model, mean with its "
              f"{level} percentile bootstrap interval; P(policy > {base}) as rliable defines it")
    return [first] + ([second] if rows2 else [])


def markdown(table):
    head, rows, note = table
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out) + f"\n\n{note}.\n"


LATEX_ESCAPES = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
                 "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}


def latex_text(text):
    out = "".join(LATEX_ESCAPES.get(ch, ch) for ch in text)
    out = out.replace("+-", r"$\pm$").replace("->", r"$\to$").replace(">=", r"$\geq$")
    return out.replace(">", "$>$").replace("<", "$<$")


def latex(table):
    head, rows, note = table
    labels = 2 if head[0] == "models" else 1  # text columns left, numbers right
    out = [r"\begin{tabular}{" + "l" * labels + "r" * (len(head) - labels) + "}",
           r"\toprule", " & ".join(latex_text(h) for h in head) + r" \\", r"\midrule"]
    out += [" & ".join(latex_text(c) for c in r) + r" \\" for r in rows]
    out += [r"\bottomrule", r"\end{tabular}", "% " + latex_text(note)]
    return "\n".join(out) + "\n"


def main(argv):
    parser = Parser(prog="results_tables.py", description="Prints the Experiment tables from summary.json.")
    parser.add_argument("results_dir")
    parser.add_argument("--format", choices=["markdown", "latex"], default="markdown")
    args = parser.parse_args(argv[1:])
    try:
        made = tables(args.results_dir)
    except Failure as e:
        print(f"results_tables.py: {e}", file=sys.stderr)
        return 1
    command = f"scripts/results_tables.py {args.results_dir}" + (" --format latex" if args.format == "latex" else "")
    render = markdown if args.format == "markdown" else latex
    lead = f"<!-- generated by {command} -->\n" if args.format == "markdown" else f"% generated by {command}\n"
    sys.stdout.write(lead + "\n".join(render(t) for t in made))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
