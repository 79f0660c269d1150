#!/usr/bin/env python3
"""A shipped Experiment 1 model under the reflection policy, 100 episodes, in a plain loop.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/evaluate_reflection.py
"""
import pathlib

import numpy as np
import symx

config = pathlib.Path(__file__).resolve().parents[2] / "configs" / "experiment1.yaml"
policy = symx.Policy.from_config(config, policy="reflection", model="exp1/a2c_seed004")
env = symx.make_env("widowx_reach", 100, autoreset="disabled")  # 100 episodes in lockstep
obs, _ = env.reset(seed=1000)                                   # episodes 0-99 of seed 1000, as symx run
returns, wins = np.zeros(100), np.zeros(len(policy.candidates))
for _ in range(env.episode_steps):
    actions, info = policy.act(obs, info=True)
    obs, rewards, terminated, truncated, infos = env.step(actions)
    returns += rewards
    wins += np.bincount(info["view"], minlength=len(wins))
print(f"reflection: success {infos['success'].mean():.0%}, mean return {returns.mean():.3f}, "
      f"steps won: {dict(zip(policy.candidates, (wins / wins.sum()).round(3)))}")
