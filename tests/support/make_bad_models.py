#!/usr/bin/env python3
"""Model files that are wrong in the ways users get them wrong, for model_test.

    /usr/bin/python3 make_bad_models.py OUT_DIR models/export_example.py

Writes good.pt (TorchScript), state_dict.pt and legacy.pt (torch.save of a
state_dict, zip and pre-1.6 formats), module_pickle.pt (torch.save of a
module), obs14.pt (TorchScript for 14 observations) and extra.pt
(value(obs, extra)). Needs python3-torch: the test fails, not skips, without it.
"""
import os
import sys

import torch
from torch import nn
out = sys.argv[1]
torch.manual_seed(0)
# imported by name: a class from runpy would be named '<run_path>.ActorCritic', which TorchScript cannot read back
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[2])))
from export_example import ActorCritic as AC  # noqa: E402
m = AC().eval()
torch.save(m.state_dict(), out + "/state_dict.pt")
torch.save(m.state_dict(), out + "/legacy.pt", _use_new_zipfile_serialization=False)
torch.jit.save(torch.jit.script(m), out + "/good.pt")
class Small(nn.Module):
    def __init__(self):
        super().__init__()
        self.actor = nn.Sequential(nn.Linear(14, 8), nn.Tanh(), nn.Linear(8, 6))
        self.critic = nn.Sequential(nn.Linear(14, 8), nn.Tanh(), nn.Linear(8, 1))
    @torch.jit.export
    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs).squeeze(1)
    @torch.jit.export
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        return self.actor(obs)
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.act(obs)
torch.jit.save(torch.jit.script(Small()), out + "/obs14.pt")
class Extra(nn.Module):
    @torch.jit.export
    def value(self, obs: torch.Tensor, extra: torch.Tensor) -> torch.Tensor:
        return obs.sum(1) + extra.sum(1)
    @torch.jit.export
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        return obs[:, 0:6]
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.act(obs)
torch.jit.save(torch.jit.script(Extra()), out + "/extra.pt")
torch.save(Small(), out + "/module_pickle.pt")
