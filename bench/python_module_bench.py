#!/usr/bin/env python3
"""The symx Python module against symx run, one thread each, in the same run.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_module_bench.py [BUILD_DIR] [--models N]

Workload (Experiment 1's): N shipped exp1 models x the base, rotation and
reflection policies x 100 episodes x 100 control steps. symx run steps each
job's 100 episodes in lockstep on one worker thread (-j 1) and prints its
control steps/s over the jobs (model loading excluded). The Python side is a
plain loop per job: symx.make_env("widowx_reach", 100), reset(seed), then
100 x (Policy.act(obs); env.step(actions)), with each Policy made beforehand
(loading excluded too). Prints both rates and the ratio (the goal: >= 0.5).
"""
import argparse
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def write_config(folder, models):
    files = sorted((ROOT / "models" / "exp1").glob("a2c_seed*.pt"))[:models]
    config = pathlib.Path(folder) / "bench.yaml"
    config.write_text(
        "env: {task: widowx_reach, episodes: 100, seed: 1000}\n"
        "models:\n  exp1: [" + ", ".join(str(f) for f in files) + "]\n"
        "plugins:\n  - {name: reflect_y, preset: reflection}\n  - {name: rotate_base, preset: rotation}\n"
        "policies:\n  base: {candidates: []}\n  rotation: {candidates: [rotate_base]}\n"
        "  reflection: {candidates: [reflect_y]}\n"
        "baseline: base\noutput: out\nthreads: 1\nfigures: false\n")
    return config, files


def cli_rate(symx_bin, config):
    done = subprocess.run([str(symx_bin), "run", str(config), "--fresh", "-j", "1"], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"python_module_bench: symx run failed: {done.stderr.strip()}")
    m = re.search(r"symx run: ([0-9.]+) s, ([0-9]+) control steps/s", done.stdout)
    return float(m.group(2)), float(m.group(1))


def python_rate(symx, config, files):
    policies = [symx.Policy.from_config(config, policy=p, model=str(f))
                for f in files for p in ("base", "rotation", "reflection")]
    env = symx.make_env("widowx_reach", 100, autoreset="disabled")
    steps = 0
    start = time.perf_counter()
    for policy in policies:
        obs, _ = env.reset(seed=1000, episode=0)
        for _ in range(env.episode_steps):
            obs, rewards, terminated, truncated, infos = env.step(policy.act(obs))
        steps += env.num_envs * env.episode_steps
    seconds = time.perf_counter() - start
    return steps / seconds, seconds


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build", nargs="?", default=str(ROOT / "build"))
    parser.add_argument("--models", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    build = pathlib.Path(args.build)
    sys.path.insert(0, str(build / "python"))
    import symx  # noqa: E402  (LibTorch on one thread, as symx run)

    with tempfile.TemporaryDirectory() as folder:
        config, files = write_config(folder, args.models)
        cli, py = [], []
        for _ in range(args.repeats):  # interleaved, best of each: the machine is shared
            cli.append(cli_rate(build / "bin" / "symx", config))
            py.append(python_rate(symx, config, files))
        cli_best, py_best = max(r for r, _ in cli), max(r for r, _ in py)
        jobs = 3 * len(files)
        print(f"workload: {jobs} jobs x 100 episodes x 100 steps = {jobs * 10000} control steps, one thread")
        print(f"symx run -j 1:       {cli_best / 1e3:7.1f}k control steps/s (best of {args.repeats}: "
              + ", ".join(f"{r / 1e3:.1f}k" for r, _ in cli) + ")")
        print(f"python loop, module: {py_best / 1e3:7.1f}k control steps/s (best of {args.repeats}: "
              + ", ".join(f"{r / 1e3:.1f}k" for r, _ in py) + ")")
        median = lambda rates: sorted(rates)[len(rates) // 2]  # noqa: E731
        print(f"ratio python / symx run: {py_best / cli_best:.2f} best to best, "
              f"{median([r for r, _ in py]) / median([r for r, _ in cli]):.2f} median to median (goal >= 0.5)")


if __name__ == "__main__":
    main()
