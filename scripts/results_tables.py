#!/usr/bin/python3
"""Prints the Experiment tables of docs/results.md from a symx results folder.

Every number comes from the folder's summary.json (written by `symx run`; the
episodes and timing views also read its episodes.csv), so the tables in the
docs are generated, not typed (scripts/check_results_docs.py reruns them).
By default two tables per run:

1. per policy (one row per model set and policy): success % mean +- std over
   models, success % mean and IQM with their bootstrap intervals, mean return
   with its interval, models above 90 %, models whose mean return rose against
   the baseline, models whose success is at least the baseline's, and the share
   of steps the symmetric views won;
2. against the baseline, paired by model: the mean difference of success and
   of return with their intervals, and P(policy > baseline).

--table picks one view instead (docs/results.md pastes each, under the
comment this script prints first, which names the command):
  summary    table 1 alone;  paired  table 2 alone;
  quantiles  per policy: success % mean +- std, and each model's mean return:
             mean +- std over models, min / 25 % / median / 75 % / max
             (summary.json's return_quantiles_min_q1_median_q3_max);
  wins       per policy: the share of steps each candidate won (win_fraction);
  episodes   per model set and policy, over all its episodes (episodes.csv, read
             by column name): return mean +- std (population), % successful, and
             paired by (model, episode) with the baseline: the mean return
             difference, its std, episodes better / worse, the median difference;
  timing     per results folder (several may be given): provenance.wall_seconds,
             provenance.evaluation_seconds, the control steps (the sum of
             episodes.csv's steps column) and control steps per evaluating second.
--policies a,b,c keeps those policies, in that order (the baseline's row only
where it is named).

Any failure is one line on stderr naming the file, exit status 1; a usage
error is one line, exit status 2. Only the Python standard library is used.

usage: results_tables.py RESULTS_DIR [--format markdown|latex]
         [--table summary|paired|quantiles|wins|episodes|timing] [--policies A,B,...]
       results_tables.py RESULTS_DIR... --table timing
"""
import argparse
import contextlib
import csv
import json
import math
import os
import sys


class Failure(Exception):
    """One line for the user: the file and what is wrong with it."""


USAGE = ("results_tables.py RESULTS_DIR [--format markdown|latex] "
         "[--table summary|paired|quantiles|wins|episodes|timing] [--policies A,B,...]")


class Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"results_tables.py: {message} (usage: {USAGE})", file=sys.stderr)
        sys.exit(2)


@contextlib.contextmanager
def reading(path, malformed, what):
    """Turns the errors of reading a results file into one Failure line:
    missing, unreadable, or one of `malformed` (then "not <what> (...)")."""
    try:
        yield
    except FileNotFoundError:
        raise Failure(f"{path}: no such file (expected a results folder of symx run)") from None
    except OSError as e:
        raise Failure(f"{path}: {e.strerror or e}") from None
    except malformed as e:
        raise Failure(f"{path}: not {what} ({e})") from None


def load_summary(folder):
    path = os.path.join(folder, "summary.json")
    with reading(path, (json.JSONDecodeError, UnicodeDecodeError), "valid JSON"):
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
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


def selected(items, policies, path, what):
    """The items (groups or comparisons) of the named policies, in that order within each model set."""
    if policies is None:
        return list(items)
    known = [i.get("policy") for i in items if isinstance(i, dict)]
    for p in policies:
        if what == "groups" and p not in known:
            raise Failure(f"{path}: --policies: no policy {p} in groups (the run has: {', '.join(dict.fromkeys(known))})")
    sets = list(dict.fromkeys(i.get("model_set") for i in items if isinstance(i, dict)))
    chosen = [i for i in items if isinstance(i, dict) and i.get("policy") in policies]
    return sorted(chosen, key=lambda i: (sets.index(i.get("model_set")), policies.index(i.get("policy"))))


def context(s, path):
    """What every table's rows need: the baseline, the groups, and whether to name model sets."""
    baseline = field(s, "baseline", str, path)
    groups = field(s, "groups", list, path)
    for i, g in enumerate(groups):
        if not isinstance(g, dict):
            raise Failure(f"{path}: groups[{i}]: expected an object")
    sets = list(dict.fromkeys(g["model_set"] for g in groups if isinstance(g.get("model_set"), str)))
    return baseline, groups, len(sets) > 1


def tables(folder, policies=None):
    path, s = load_summary(folder)
    baseline = field(s, "baseline", str, path)
    episodes = field(s, "episodes_per_model", int, path)
    st = field(s, "statistics", dict, path)
    resamples = field(st, "resamples", int, path, "statistics.")
    seed = field(st, "seed", int, path, "statistics.")
    confidence = field(st, "confidence", float, path, "statistics.")
    _, groups, several = context(s, path)
    level = f"{100 * confidence:g} %"
    base = baseline or "baseline"

    head = (["models"] if several else []) + [
        "policy", "n", "success % mean +- std", f"success % mean [{level} CI]", f"success % IQM [{level} CI]",
        f"mean return [{level} CI]", "above 90 %", f"reward rose vs {base}", f"success >= {base}",
        "steps won by the symmetries"]
    rows = []
    for g in selected(groups, policies, path, "groups"):
        where = f"groups[{groups.index(g)}]."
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
    comparisons = field(s, "comparisons", list, path)
    for c in selected(comparisons, policies, path, "comparisons"):
        where = f"comparisons[{comparisons.index(c)}]."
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


def number_list(obj, key, size, path, where):
    values = field(obj, key, list, path, where)
    if len(values) != size or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise Failure(f"{path}: {where}{key}: expected {size} numbers")
    return values


def quantiles_table(folder, policies):
    path, s = load_summary(folder)
    _, groups, several = context(s, path)
    episodes = field(s, "episodes_per_model", int, path)
    head = (["models"] if several else []) + [
        "policy", "n", "success % mean +- std", "mean return per model: mean +- std",
        "mean return per model: min / 25 % / median / 75 % / max"]
    rows = []
    for g in selected(groups, policies, path, "groups"):
        where = f"groups[{groups.index(g)}]."
        q = number_list(g, "return_quantiles_min_q1_median_q3_max", 5, path, where)
        rows.append(([g["model_set"]] if several else []) + [
            field(g, "policy", str, path, where), str(field(g, "models", int, path, where)),
            f"{num(field(g, 'success_mean_percent', float, path, where))} +- "
            f"{num(field(g, 'success_std_percent', float, path, where))}",
            f"{num(field(g, 'return_mean', float, path, where))} +- {num(field(g, 'return_std', float, path, where))}",
            " / ".join(num(v) for v in q)])
    return [(head, rows, f"a model's mean return is over its {episodes} episodes; std over models (population); "
             "quantiles as summary.json's return_quantiles_min_q1_median_q3_max")]


def wins_table(folder, policies):
    path, s = load_summary(folder)
    _, groups, several = context(s, path)
    head = (["models"] if several else []) + ["policy", "choose", "steps won per candidate"]
    rows = []
    for g in selected(groups, policies, path, "groups"):
        where = f"groups[{groups.index(g)}]."
        choose = field(g, "choose", str, path, where)
        labels = field(g, "candidates", list, path, where)
        wins = number_list(g, "win_fraction", len(labels), path, where)
        won = ", ".join(f"{label} {100.0 * w:.1f} %" for label, w in zip(labels, wins))
        rows.append(([g["model_set"]] if several else []) + [
            field(g, "policy", str, path, where), choose,
            won if choose in ("value", "q") else "averaged (no view chose the action)"])
    return [(head, rows, "share of all steps of the policy's episodes at which each candidate's view was chosen "
             "(summary.json's win_fraction; identity is the state as observed)")]


def read_episodes(folder):
    """episodes.csv's rows as dicts, read by column name."""
    path = os.path.join(folder, "episodes.csv")
    with reading(path, (csv.Error, UnicodeDecodeError), "a CSV file"):
        with open(path, encoding="utf-8", newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            columns = reader.fieldnames or []
    return path, columns, rows


def episode_value(row, column, kind, path, line):
    try:
        return kind(row[column])
    except (TypeError, ValueError):
        raise Failure(f"{path}: line {line}: {column}: expected a number, got {row[column]!r}") from None


def median(values):
    v = sorted(values)
    n = len(v)
    return math.nan if n == 0 else (v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2]))


def episodes_table(folder, policies):
    path, s = load_summary(folder)
    baseline, groups, several = context(s, path)
    csv_path, columns, rows = read_episodes(folder)
    for needed in ("model_set", "model", "policy", "episode", "return", "success"):
        if needed not in columns:
            raise Failure(f"{csv_path}: no column {needed} (expected episodes.csv of symx run)")
    returns, successes = {}, {}  # (model set, policy) -> {(model, episode): return}, [success]
    for line, r in enumerate(rows, start=2):
        key = (r["model_set"], r["policy"])
        ret = episode_value(r, "return", float, csv_path, line)
        returns.setdefault(key, {})[(r["model"], episode_value(r, "episode", int, csv_path, line))] = ret
        successes.setdefault(key, []).append(episode_value(r, "success", int, csv_path, line))
    base = baseline or "baseline"
    head = (["models"] if several else []) + [
        "policy", "episodes", "return mean +- std", "success % of episodes",
        f"return - {base}: mean +- std", f"better / worse than {base}", "median difference"]
    out = []
    for g in selected(groups, policies, path, "groups"):
        key = (g["model_set"], g["policy"])
        ret = returns.get(key)
        if not ret:
            raise Failure(f"{csv_path}: no episodes of model set {key[0]}, policy {key[1]}")
        values = list(ret.values())
        mean = sum(values) / len(values)
        std = math.sqrt(sum((v - mean) ** 2 for v in values) / len(values))
        cells = [g["policy"], str(len(values)), f"{num(mean)} +- {num(std)}",
                 f"{100.0 * sum(successes[key]) / len(successes[key]):.1f}"]
        paired = returns.get((g["model_set"], baseline), {})
        if g["policy"] == baseline or not paired:
            cells += ["-", "-", "-"]
        else:
            missing = [e for e in ret if e not in paired]
            if missing:
                raise Failure(f"{csv_path}: model {missing[0][0]} episode {missing[0][1]} under {g['policy']} "
                              f"has no episode under {base} to pair with")
            d = [ret[e] - paired[e] for e in ret]
            dm = sum(d) / len(d)
            ds = math.sqrt(sum((v - dm) ** 2 for v in d) / len(d))
            cells += [f"{num(dm, True)} +- {num(ds)}",
                      f"{sum(v > 0 for v in d)} / {sum(v < 0 for v in d)}", num(median(d), True)]
        out.append(([g["model_set"]] if several else []) + cells)
    return [(head, out, f"over every episode of episodes.csv (all models of the set pooled); std: population; "
             f"difference: the same model and episode under the policy and under {base}")]


def thousands(value):
    return f"{value / 1e6:.2f}M" if value >= 1e6 else f"{value / 1e3:.1f}k" if value >= 1e3 else f"{value:.0f}"


def seconds(value):
    return "-" if value is None else f"{value:.1f} s"


def timing_table(folders, policies):
    head = ["results", "cores", "jobs", "control steps", "wall time", "evaluating", "control steps/s"]
    rows = []
    for folder in folders:
        path, s = load_summary(folder)
        _, groups, _ = context(s, path)
        p = field(s, "provenance", dict, path)
        wall = field(p, "wall_seconds", float, path, "provenance.")
        evaluating = field(p, "evaluation_seconds", float, path, "provenance.")
        jobs = sum(field(g, "models", int, path, f"groups[{i}].") for i, g in enumerate(groups))
        csv_path, columns, episodes = read_episodes(folder)
        steps = "-"
        rate = "-"
        if "steps" in columns:
            total = sum(episode_value(r, "steps", int, csv_path, line) for line, r in enumerate(episodes, start=2))
            steps = thousands(total)
            if evaluating:
                rate = thousands(total / evaluating)
        rows.append([folder, str(field(p, "cores", int, path, "provenance.")), str(jobs), steps, seconds(wall), seconds(evaluating), rate])
    return [(head, rows, "wall and evaluation times: summary.json's provenance (a measurement of that run on "
             "its machine, with cores: the machine's core count); control steps: the sum of episodes.csv's steps column (- where it has none); a job is one model under one policy")]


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


TABLES = ["summary", "paired", "quantiles", "wins", "episodes", "timing"]


def main(argv):
    parser = Parser(prog="results_tables.py", description="Prints the Experiment tables from summary.json.")
    parser.add_argument("results_dir", nargs="+")
    parser.add_argument("--format", choices=["markdown", "latex"], default="markdown")
    parser.add_argument("--table", choices=TABLES)
    parser.add_argument("--policies", help="comma-separated policies, in the order of the rows")
    args = parser.parse_args(argv[1:])
    if len(args.results_dir) > 1 and args.table != "timing":
        parser.error(f"unrecognized arguments: {' '.join(args.results_dir[1:])} (several RESULTS_DIRs: --table timing only)")
    policies = None
    if args.policies is not None:
        policies = args.policies.split(",")
        if args.table == "timing" or not all(policies) or len(set(policies)) != len(policies):
            parser.error("--policies: expected distinct comma-separated policy names (not with --table timing)")
    folder = args.results_dir[0]
    try:
        if args.table is None:
            made = tables(folder, policies)
        elif args.table in ("summary", "paired"):
            made = tables(folder, policies)
            made = made[:1] if args.table == "summary" else made[1:]
        elif args.table == "timing":
            made = timing_table(args.results_dir, policies)
        else:
            made = {"quantiles": quantiles_table, "wins": wins_table, "episodes": episodes_table}[args.table](
                folder, policies)
    except Failure as e:
        print(f"results_tables.py: {e}", file=sys.stderr)
        return 1
    if not made or not made[0][1]:
        print(f"results_tables.py: {os.path.join(folder, 'summary.json')}: no rows for --table "
              f"{args.table or 'summary'}", file=sys.stderr)
        return 1
    command = "scripts/results_tables.py " + " ".join(args.results_dir)
    command += " --format latex" if args.format == "latex" else ""
    command += f" --table {args.table}" if args.table else ""
    command += f" --policies {args.policies}" if args.policies is not None else ""
    render = markdown if args.format == "markdown" else latex
    lead = f"<!-- generated by {command} -->\n" if args.format == "markdown" else f"% generated by {command}\n"
    sys.stdout.write(lead + "\n".join(render(t) for t in made))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
