#!/usr/bin/env python3
"""Your own PyTorch actor-critic, exported as TorchScript and used from Python.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/own_model.py [OUT.pt]

The model file contract (docs/models.md): a TorchScript module with
    value(obs: Tensor[B, obs_dim]) -> Tensor[B]        the critic V(o)
    act(obs: Tensor[B, obs_dim])   -> Tensor[B, act_dim]  the deterministic action
on raw observations (any normalisation inside the module). Here: a small
network for the reacher (obs 10, act 2) with fresh weights; put yours in.
symx checks the file when it loads it (methods, shapes, finite numbers).
"""
import sys
import tempfile

import numpy as np
import torch
from torch import nn

import symx  # after torch: both use Debian's LibTorch; symx keeps it on one thread, as symx run

env = symx.make_env("reacher", 50, autoreset="disabled")


class MyActorCritic(nn.Module):
    def __init__(self, obs_dim: int, act_dim: int):
        super().__init__()
        self.pi = nn.Sequential(nn.Linear(obs_dim, 32), nn.Tanh(), nn.Linear(32, act_dim), nn.Tanh())
        self.v = nn.Sequential(nn.Linear(obs_dim, 32), nn.Tanh(), nn.Linear(32, 1))

    @torch.jit.export
    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.v(obs).squeeze(1)

    @torch.jit.export
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        return self.pi(obs)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.act(obs)


torch.manual_seed(0)
folder = tempfile.TemporaryDirectory()
path = sys.argv[1] if len(sys.argv) > 1 else f"{folder.name}/my_model.pt"
torch.jit.save(torch.jit.script(MyActorCritic(env.obs_dim, env.act_dim).eval()), path)

# the same file under the base policy and under the reacher's reflection preset
for name, kwargs in [("base", {}),
                     ("reflection", dict(plugins=[{"name": "mirror", "preset": "reflection"}], candidates=["mirror"]))]:
    policy = symx.Policy(path, task="reacher", **kwargs)
    obs, _ = env.reset(seed=0)
    returns = np.zeros(env.num_envs)
    for _ in range(env.episode_steps):
        obs, rewards, terminated, truncated, infos = env.step(policy.act(obs))
        returns += rewards
    print(f"{name}: mean return {returns.mean():.3f} over {env.num_envs} episodes ({path})")
