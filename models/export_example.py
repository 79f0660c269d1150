#!/usr/bin/env python3
"""A model file for symx from plain PyTorch (contract 1 of docs/models.md).

    /usr/bin/python3 models/export_example.py OUT.pt

A model is a TorchScript module with two methods on *raw* observations:
    value(obs: Tensor[B, 15]) -> Tensor[B]     the critic V(o)
    act(obs: Tensor[B, 15])   -> Tensor[B, 6]  the deterministic action (policy mean)
Observation normalisation, if the model was trained with it, lives inside the
module (here: frozen mean/var buffers and a clip, as VecNormalize does). This
example has the trainer's architecture (separate actor and critic MLPs
15-64-64, tanh) with freshly initialised weights; put trained weights and
statistics into the same shapes to ship a real model.
"""
import sys

try:
    import torch
    from torch import nn
except ImportError as e:  # 77: the symx test fails, saying python3-torch is missing
    print(f"export_example.py: {e}", file=sys.stderr)
    sys.exit(77)

OBS_DIM = 15
ACT_DIM = 6


class ActorCritic(nn.Module):
    def __init__(self, hidden: int = 64):
        super().__init__()
        self.actor = nn.Sequential(
            nn.Linear(OBS_DIM, hidden), nn.Tanh(),
            nn.Linear(hidden, hidden), nn.Tanh(),
            nn.Linear(hidden, ACT_DIM))
        self.critic = nn.Sequential(
            nn.Linear(OBS_DIM, hidden), nn.Tanh(),
            nn.Linear(hidden, hidden), nn.Tanh(),
            nn.Linear(hidden, 1))
        # VecNormalize's frozen statistics (float64, as SB3 keeps them)
        self.register_buffer("obs_mean", torch.zeros(OBS_DIM, dtype=torch.float64))
        self.register_buffer("obs_var", torch.ones(OBS_DIM, dtype=torch.float64))
        self.clip_obs = 10.0
        self.epsilon = 1e-8

    def normalize(self, obs: torch.Tensor) -> torch.Tensor:
        z = (obs.double() - self.obs_mean) / torch.sqrt(self.obs_var + self.epsilon)
        return torch.clamp(z, -self.clip_obs, self.clip_obs).float()

    @torch.jit.export
    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(self.normalize(obs)).squeeze(1)

    @torch.jit.export
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        return self.actor(self.normalize(obs))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.act(obs)


def main() -> int:
    if len(sys.argv) != 2:
        print("usage: export_example.py OUT.pt", file=sys.stderr)
        return 2
    torch.manual_seed(0)
    model = ActorCritic().eval()
    scripted = torch.jit.script(model)
    obs = torch.zeros(2, OBS_DIM)
    assert scripted.value(obs).shape == (2,)
    assert scripted.act(obs).shape == (2, ACT_DIM)
    torch.jit.save(scripted, sys.argv[1])
    print(f"wrote {sys.argv[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
