"""TorchScript modules in symx's model contract (docs/models.md), built from
an SB3 policy state dict (shared/spec/sb3_format.md sections 2 and 3).

Layer sizes come from the weights; activation and squashing from the data.
Every key of the state dict must be used (or be a target network): an
unknown key is an error, never silently dropped.
"""
import re
from typing import List

import torch
from torch import nn

from sb3_zip import ImportFailure

ACTIVATIONS = {"Tanh": nn.Tanh, "ReLU": nn.ReLU, "ELU": nn.ELU, "LeakyReLU": nn.LeakyReLU,
               "Sigmoid": nn.Sigmoid, "GELU": nn.GELU, "SiLU": nn.SiLU}


class Normalizer(nn.Module):
    """VecNormalize's observation normalisation, frozen:
    clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs) in float64, then float32."""

    def __init__(self, mean, var, epsilon: float, clip_obs: float, enabled: bool):
        super().__init__()
        self.register_buffer("obs_mean", torch.as_tensor(mean, dtype=torch.float64).reshape(-1))
        self.register_buffer("obs_var", torch.as_tensor(var, dtype=torch.float64).reshape(-1))
        self.epsilon = float(epsilon)
        self.clip_obs = float(clip_obs)
        self.normalize_obs = bool(enabled)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        if self.normalize_obs:
            x = (obs.to(torch.float64) - self.obs_mean) / torch.sqrt(self.obs_var + self.epsilon)
            return torch.clamp(x, -self.clip_obs, self.clip_obs).to(torch.float32)
        return obs.to(torch.float32)


class Sb3ActorCritic(nn.Module):
    """A2C/PPO ActorCriticPolicy: value(obs) -> [B], act(obs) -> [B, A] (the Gaussian's
    mean, as SB3's predict(deterministic=True) before its clip; with squash_output
    (gSDE only) unscale(tanh(mean)))."""

    def __init__(self, norm: Normalizer, shared: nn.Sequential, pi: nn.Sequential, vf: nn.Sequential,
                 action_net: nn.Linear, value_net: nn.Linear, squash: bool, low, high):
        super().__init__()
        self.norm = norm
        self.shared_net = shared
        self.policy_net = pi
        self.value_net_latent = vf
        self.action_net = action_net
        self.value_net = value_net
        self.squash_output = bool(squash)
        self.register_buffer("action_low", torch.as_tensor(low, dtype=torch.float32))
        self.register_buffer("action_high", torch.as_tensor(high, dtype=torch.float32))

    @torch.jit.export
    def value(self, obs: torch.Tensor) -> torch.Tensor:
        h = self.shared_net(self.norm(obs).flatten(1))
        return self.value_net(self.value_net_latent(h))[:, 0]

    @torch.jit.export
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        h = self.shared_net(self.norm(obs).flatten(1))
        mean = self.action_net(self.policy_net(h))
        if self.squash_output:
            mean = self.action_low + 0.5 * (torch.tanh(mean) + 1.0) * (self.action_high - self.action_low)
        return mean

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.act(obs)


class Sb3ActorQ(nn.Module):
    """SAC/TD3/DDPG: act(obs) = the actor's deterministic action rescaled to the action
    bounds; q(obs, act) = min over the critics of Q_i(obs, act) (act in env units, as act
    returns it); value(obs) = q(obs, act(obs)), for loaders that require value()."""

    def __init__(self, norm: Normalizer, latent: nn.Sequential, mu: nn.Sequential, tanh_after_mu: bool,
                 critics: List[nn.Sequential], low, high):
        super().__init__()
        self.norm = norm
        self.latent_pi = latent
        self.mu = mu
        self.tanh_after_mu = bool(tanh_after_mu)
        self.critics = nn.ModuleList(critics)
        self.register_buffer("action_low", torch.as_tensor(low, dtype=torch.float32))
        self.register_buffer("action_high", torch.as_tensor(high, dtype=torch.float32))

    def _scaled_action(self, f: torch.Tensor) -> torch.Tensor:
        a = self.mu(self.latent_pi(f))
        if self.tanh_after_mu:
            a = torch.tanh(a)
        return a

    def _min_q(self, f: torch.Tensor, scaled: torch.Tensor) -> torch.Tensor:
        x = torch.cat([f, scaled], dim=1)
        qs: List[torch.Tensor] = []
        for critic in self.critics:
            qs.append(critic(x)[:, 0])
        return torch.stack(qs, dim=0).min(dim=0).values

    @torch.jit.export
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        a = self._scaled_action(self.norm(obs).flatten(1))
        return self.action_low + 0.5 * (a + 1.0) * (self.action_high - self.action_low)

    @torch.jit.export
    def q(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        scaled = 2.0 * (act.to(torch.float32) - self.action_low) / (self.action_high - self.action_low) - 1.0
        return self._min_q(self.norm(obs).flatten(1), scaled)

    @torch.jit.export
    def value(self, obs: torch.Tensor) -> torch.Tensor:
        f = self.norm(obs).flatten(1)
        return self._min_q(f, self._scaled_action(f))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.act(obs)


class StateDict:
    """The policy's tensors, with a record of which were used."""

    def __init__(self, state):
        self.state = state
        self.used = set()

    def has_prefix(self, prefix):
        return any(k.startswith(prefix) for k in self.state)

    def linear_chain(self, prefix):
        """(index, weight, bias) of the Linear layers prefix.N.weight/bias, by N."""
        pattern = re.compile(re.escape(prefix) + r"(\d+)\.(weight|bias)$")
        found = {}
        for key in self.state:
            m = pattern.match(key)
            if m:
                found.setdefault(int(m.group(1)), {})[m.group(2)] = key
        chain = []
        for index in sorted(found):
            parts = found[index]
            if "weight" not in parts or "bias" not in parts:
                raise ImportFailure("policy.pth: " + prefix + str(index) + " has no " +
                                    ("bias" if "weight" in parts else "weight"))
            w, b = self.state[parts["weight"]], self.state[parts["bias"]]
            if w.dim() != 2 or b.dim() != 1 or b.shape[0] != w.shape[0]:
                raise ImportFailure("policy.pth: " + parts["weight"] + " has shape " + str(tuple(w.shape)) +
                                    " with bias " + str(tuple(b.shape)) + ": not a Linear layer")
            self.used.update(parts.values())
            chain.append((index, w, b))
        return chain

    def linear(self, prefix):
        w, b = prefix + "weight", prefix + "bias"
        if w not in self.state or b not in self.state:
            raise ImportFailure("policy.pth: no " + (w if w not in self.state else b))
        self.used.update([w, b])
        return make_linear(self.state[w], self.state[b])

    def use(self, key):
        if key in self.state:
            self.used.add(key)

    def check_all_used(self, ignored_prefixes=()):
        for key in sorted(self.state):
            if key not in self.used and not key.startswith(tuple(ignored_prefixes)):
                raise ImportFailure("policy.pth: unexpected key " + key +
                                    " (only MLP policies with a parameter-free feature extractor are supported)")


def make_linear(w, b):
    layer = nn.Linear(w.shape[1], w.shape[0])
    with torch.no_grad():
        layer.weight.copy_(w)
        layer.bias.copy_(b)
    return layer


def mlp(chain, prefix, in_dim, activation, act_after_last):
    """nn.Sequential of the chain with the activation after every Linear but
    (unless act_after_last) the last; checks the widths fit together."""
    layers, width = [], in_dim
    for n, (index, w, b) in enumerate(chain):
        if w.shape[1] != width:
            raise ImportFailure("policy.pth: " + prefix + str(index) + ".weight has " + str(w.shape[1]) +
                                " inputs, expected " + str(width))
        layers.append(make_linear(w, b))
        if act_after_last or n + 1 < len(chain):
            layers.append(ACTIVATIONS[activation]())
        width = w.shape[0]
    return nn.Sequential(*layers), width, [int(w.shape[0]) for _, w, _ in chain]
