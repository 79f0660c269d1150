#!/usr/bin/env python3
"""The symmetry exploitation policy as a Python user would write it, one env
and one model call per query (Algorithm 1 per step), against symx's engine,
in the same run, one thread each; prints both rates and the ratio.

    /usr/bin/python3 bench/python_loop_bench.py [BUILD_DIR]

The Python side uses a shipped TorchScript model and the NumPy twin of the
environment from models/tools/a2c_reference.py; the engine side is
build/bin/runtime_bench's BM_Engine (same workload per step: base, rotation
and reflection policies on a 15-64-64 actor-critic).
"""
import os
import subprocess
import sys
import time

import numpy as np
import torch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "models", "tools"))
from a2c_reference import Env  # noqa: E402  the NumPy twin of the WidowX reach env

REFLECT_OBS = np.ones(15, np.float32)
REFLECT_OBS[[1, 4, 7, 9]] = -1.0
REFLECT_ACT = np.ones(6, np.float32)
REFLECT_ACT[0] = -1.0


def rotate(o):
    m = o.copy()
    c, s = np.cos(-o[9]), np.sin(-o[9])
    for v in (0, 3, 6):
        m[v], m[v + 1] = c * o[v] - s * o[v + 1], s * o[v] + c * o[v + 1]
    m[9] = 0.0
    return m


def python_loop(model, episodes):
    env = Env(1)
    steps = 0
    start = time.perf_counter()
    with torch.inference_mode():
        for policy in ("base", "rotation", "reflection"):
            for e in range(episodes):
                env.reset(0, 0, e)
                for _ in range(100):
                    o = env.obs(0)
                    if policy == "base":
                        a = model.act(torch.from_numpy(o[None]))[0].numpy()
                    else:
                        om = rotate(o) if policy == "rotation" else o * REFLECT_OBS
                        v = model.value(torch.from_numpy(o[None]))[0].item()
                        vm = model.value(torch.from_numpy(om[None]))[0].item()
                        if v >= vm:
                            a = model.act(torch.from_numpy(o[None]))[0].numpy()
                        else:
                            a = model.act(torch.from_numpy(om[None]))[0].numpy()
                            if policy == "reflection":
                                a = a * REFLECT_ACT
                    env.step(0, a)
                    steps += 1
    return steps / (time.perf_counter() - start)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
    torch.set_num_threads(1)
    model = torch.jit.load(os.path.join(ROOT, "models", "exp1", "a2c_seed000.pt"))
    python_rate = python_loop(model, episodes=10)
    out = subprocess.run([os.path.join(build, "bin", "runtime_bench"), "--benchmark_filter=BM_Engine",
                          "--benchmark_color=false"], check=True, capture_output=True, text=True).stdout
    line = next(l for l in out.splitlines() if l.startswith("BM_Engine: "))
    engine_rate = float(line.split()[1])
    print(f"python per-step loop {python_rate:,.0f} control steps/s, symx engine {engine_rate:,.0f} "
          f"control steps/s: {engine_rate / python_rate:.0f}x (one thread each)")


if __name__ == "__main__":
    main()
