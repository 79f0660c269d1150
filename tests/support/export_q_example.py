"""The Q contract's plain-PyTorch example (docs/models.md "The Q contract"):
a TD3-style actor with twin critics, scripted and saved with torch.jit.save.

  /usr/bin/python3 tests/support/export_q_example.py OUT.pt [SEED]
"""
import sys

import torch
import torch.nn as nn


class Model(nn.Module):
    def __init__(self, obs_dim: int = 3, act_dim: int = 1, high: float = 2.0):
        super().__init__()
        self.pi = nn.Sequential(nn.Linear(obs_dim, 64), nn.ReLU(), nn.Linear(64, act_dim), nn.Tanh())
        self.qf0 = nn.Sequential(nn.Linear(obs_dim + act_dim, 64), nn.ReLU(), nn.Linear(64, 1))
        self.qf1 = nn.Sequential(nn.Linear(obs_dim + act_dim, 64), nn.ReLU(), nn.Linear(64, 1))
        self.high = high

    @torch.jit.export
    def act(self, obs):
        return self.high * self.pi(obs)  # env units

    @torch.jit.export
    def q(self, obs, act):
        x = torch.cat([obs, act / self.high], 1)  # the critics saw [-1, 1] actions in training
        return torch.min(self.qf0(x), self.qf1(x)).squeeze(1)

    @torch.jit.export
    def value(self, obs):
        return self.q(obs, self.act(obs))


if __name__ == "__main__":
    torch.manual_seed(int(sys.argv[2]) if len(sys.argv) > 2 else 0)
    torch.jit.save(torch.jit.script(Model().eval()), sys.argv[1])
