#!/usr/bin/env python3
"""An independent check of the C++ A2C trainer against Stable-Baselines3's A2C semantics.

    /usr/bin/python3 models/tools/a2c_reference.py SEED UPDATES INITIAL.bin FINAL.bin [random_base]

Written the way SB3 does it, in plain PyTorch/NumPy: VecNormalize's RunningMeanStd (float64),
reward normalisation by the running std of the discounted return, time-limit bootstrapping with
the normalised terminal observation, RolloutBuffer.compute_returns_and_advantage, nn.Linear
networks, torch.distributions.Normal log-probs, autograd, clip_grad_norm_ and torch.optim.RMSprop.
The environment is a NumPy twin of the WidowX reach task (forward kinematics from the URDF table),
and the random numbers are the trainer's own streams (SplitMix64 training episodes, Box-Muller action
noise), so both sides see the same episodes and the same noise.

INITIAL.bin: the model's flat float32 parameters before training (A2CEnsemble::Parameters).
FINAL.bin: the flat parameters after UPDATES updates, then the observation mean and var (float64).
Prints the differences; exits 1 if the parameters differ by more than 1e-3 (a semantic
difference such as a missing bootstrap gives ~0.1; float noise gives ~1e-5).
"""
import math
import sys

try:
    import numpy as np
    import torch
    from torch import nn
except ImportError as e:  # 77: the test fails, saying python3-torch / python3-numpy are missing
    print(f"a2c_reference.py: {e}", file=sys.stderr)
    sys.exit(77)
M64 = (1 << 64) - 1
class SplitMix64:
    def __init__(s, seed): s.state = seed & M64
    def next(s):
        s.state = (s.state + 0x9E3779B97F4A7C15) & M64
        z = s.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
        return z ^ (z >> 31)
    def uniform(s, lo=0.0, hi=1.0): return lo + (hi - lo) * ((s.next() >> 11) * 2.0**-53)
def episode_stream(seed, ep):
    mix = SplitMix64(seed ^ 0x5851F42D4C957F2D)
    return SplitMix64(mix.next() ^ ((ep * 0xD1342543DE82EF95 + 0x2545F4914F6CDD1D) & M64))
def training_stream(seed, ep):  # seeding.h TrainingEpisodeStream: training has its own streams
    domain = SplitMix64(seed ^ 0x73796D7874726169); domain.next()
    return episode_stream(domain.next(), ep)
def stream_seed(seed, stream):
    mix = SplitMix64((seed * 0x9E3779B97F4A7C15 + stream * 0xC2B2AE3D27D4EB4F + 0x165667B19E3779F9) & M64)
    mix.next(); return mix.next()
class Normal:
    def __init__(s, seed): s.rng = SplitMix64(seed); s.spare = None
    def next(s):
        if s.spare is not None: v = s.spare; s.spare = None; return v
        u1 = 1.0 - s.rng.uniform(); u2 = s.rng.uniform(); r = math.sqrt(-2 * math.log(u1))
        s.spare = r * math.sin(2 * math.pi * u2); return r * math.cos(2 * math.pi * u2)
START = np.array([0.015339807878856412, -1.2931458041875956, 1.0109710760673565, -1.3537670644267164, -0.07158577010132992])
SCALE = np.array([0.025, 0.0125, 0.0125, 0.0125, 0.025])
def rz(a): c, s = math.cos(a), math.sin(a); return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
def ry(a): c, s = math.cos(a), math.sin(a); return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
def fk(q):
    p = np.array([0, 0, 0.125]); R = rz(q[0]); R = R @ ry(q[1])
    p = p + R @ np.array([0.04825, 0, 0.14203]); R = R @ ry(math.pi / 2) @ ry(q[2])
    p = p + R @ np.array([0, 0, 0.14203]); R = R @ ry(q[3])
    p = p + R @ np.array([0, 0, 0.0715]); R = R @ rz(q[4])
    return p + R @ np.array([0, 0, 0.043])
class Env:
    def __init__(s, n, random_base=False): s.n = n; s.q = np.zeros((n, 5)); s.goal = np.zeros((n, 3)); s.t = np.zeros(n, int); s.rb = random_base
    def reset(s, i, seed, ep):
        st = training_stream(seed, ep)
        s.goal[i] = [st.uniform(lo, hi) for lo, hi in zip([-0.2, -0.13, 0.26], [0.2, 0.13, 0.39])]
        s.q[i] = START
        if s.rb: s.q[i, 0] = st.uniform(-math.pi, math.pi)
        s.t[i] = 0
    def obs(s, i):
        ee = fk(s.q[i]); o = np.zeros(15, np.float32)
        o[0:3] = ee - [0, 0, 0.125]; o[3:6] = ee - s.goal[i]; o[6:9] = s.goal[i]; o[9:14] = s.q[i]; return o
    def step(s, i, a):
        a = np.clip(a.astype(np.float32), -2, 2).astype(np.float64)
        s.q[i] = np.clip(s.q[i] + a[:5] * SCALE, -3.2, 3.2); s.t[i] += 1
        d = np.linalg.norm(fk(s.q[i]) - s.goal[i]); return np.float32(-d if d >= 0.001 else 1.0), s.t[i] >= 100
class RMS:
    def __init__(s, shape=()): s.mean = np.zeros(shape); s.var = np.ones(shape); s.count = 1e-4
    def update(s, x):
        bm, bv, bc = np.mean(x, axis=0), np.var(x, axis=0), x.shape[0]
        d = bm - s.mean; tot = s.count + bc
        s.mean = s.mean + d * bc / tot
        m2 = s.var * s.count + bv * bc + np.square(d) * s.count * bc / tot
        s.var = m2 / tot; s.count = tot
def mlp(out): return nn.Sequential(nn.Linear(15, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh(), nn.Linear(64, out))
def load(flat):
    actor, critic = mlp(6), mlp(1); log_std = nn.Parameter(torch.zeros(6)); off = 0
    def take(n, shape):
        nonlocal off; t = torch.tensor(flat[off:off + n]).view(shape); off += n; return t
    for net in (actor,):
        for i in (0, 2, 4):
            l = net[i]; l.weight.data = take(l.in_features * l.out_features, (l.in_features, l.out_features)).t().contiguous(); l.bias.data = take(l.out_features, (l.out_features,))
    log_std.data = take(6, (6,))
    for i in (0, 2, 4):
        l = critic[i]; l.weight.data = take(l.in_features * l.out_features, (l.in_features, l.out_features)).t().contiguous(); l.bias.data = take(l.out_features, (l.out_features,))
    return actor, critic, log_std
def flat(actor, critic, log_std):
    out = []
    for i in (0, 2, 4): out += [actor[i].weight.data.t().reshape(-1), actor[i].bias.data]
    out.append(log_std.data)
    for i in (0, 2, 4): out += [critic[i].weight.data.t().reshape(-1), critic[i].bias.data]
    return torch.cat(out).numpy()
def main():
    if len(sys.argv) not in (5, 6):
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    seed, K = int(sys.argv[1]), int(sys.argv[2]); rb = len(sys.argv) > 5 and sys.argv[5] == "random_base"
    raw = np.fromfile(sys.argv[3], np.float32, count=10829)
    actor, critic, log_std = load(raw)
    params = list(actor.parameters()) + [log_std] + list(critic.parameters())
    opt = torch.optim.RMSprop(params, lr=7e-4, alpha=0.99, eps=1e-5, weight_decay=0)
    gamma, E, T = 0.99, 8, 5
    env = Env(E, rb); noise = Normal(stream_seed(seed, 2)); ep = 0
    obs_rms, ret_rms = RMS((15,)), RMS(()); returns = np.zeros(E)
    norm = lambda o: np.clip((o - obs_rms.mean) / np.sqrt(obs_rms.var + 1e-8), -10, 10)
    for i in range(E): env.reset(i, seed, ep); ep += 1
    o = np.stack([env.obs(i) for i in range(E)]); obs_rms.update(o); last_obs = norm(o)
    last_starts = np.ones(E, np.float32); ep_ret = np.zeros(E); rets = []
    for u in range(K):
        B = dict(obs=[], act=[], rew=[], start=[], val=[])
        for t in range(T):
            x = torch.as_tensor(last_obs).float()
            with torch.no_grad():
                mu = actor(x); v = critic(x).flatten()
                eps = torch.tensor([[noise.next() for j in range(6)] for e in range(E)], dtype=torch.float32)
                a = mu + torch.exp(log_std) * eps
            an = a.numpy(); rew = np.zeros(E, np.float32); dones = np.zeros(E, bool); term = {}
            for i in range(E):
                rew[i], dones[i] = env.step(i, np.clip(an[i], -2, 2)); ep_ret[i] += rew[i]
                if dones[i]:
                    term[i] = env.obs(i); rets.append(ep_ret[i]); ep_ret[i] = 0; env.reset(i, seed, ep); ep += 1
            newo = np.stack([env.obs(i) for i in range(E)])
            obs_rms.update(newo); new_obs = norm(newo)
            returns = returns * gamma + rew; ret_rms.update(returns)
            r = np.clip(rew / np.sqrt(ret_rms.var + 1e-8), -10, 10)
            for i in term: term[i] = norm(term[i])
            returns[dones] = 0
            for i in term:
                with torch.no_grad(): r[i] += gamma * critic(torch.as_tensor(term[i]).float()[None]).item()
            B['obs'].append(last_obs); B['act'].append(an); B['rew'].append(r.astype(np.float32)); B['start'].append(last_starts.copy()); B['val'].append(v.numpy())
            last_obs = new_obs; last_starts = dones.astype(np.float32)
        with torch.no_grad(): lv = critic(torch.as_tensor(new_obs).float()).flatten().numpy()
        adv = np.zeros((T, E), np.float32); lg = 0
        for t in reversed(range(T)):
            if t == T - 1: nnt = 1.0 - last_starts; nv = lv
            else: nnt = 1.0 - B['start'][t + 1]; nv = B['val'][t + 1]
            delta = B['rew'][t] + gamma * nv * nnt - B['val'][t]
            lg = delta + gamma * 1.0 * nnt * lg; adv[t] = lg
        ret = adv + np.stack(B['val'])
        X = torch.as_tensor(np.concatenate(B['obs'])).float(); A = torch.as_tensor(np.concatenate(B['act']))
        dist = torch.distributions.Normal(actor(X), torch.ones_like(actor(X)) * log_std.exp())
        logp = dist.log_prob(A).sum(1); values = critic(X).flatten()
        ADV = torch.as_tensor(adv.reshape(-1)); RET = torch.as_tensor(ret.reshape(-1))
        loss = -(ADV * logp).mean() + 0.5 * torch.nn.functional.mse_loss(RET, values)
        opt.zero_grad(); loss.backward(); torch.nn.utils.clip_grad_norm_(params, 0.5)
        opt.step()
    mine = flat(actor, critic, log_std)
    cpp = np.fromfile(sys.argv[4], np.float32, count=10829)
    stats = np.fromfile(sys.argv[4], np.float64, offset=10829 * 4)
    diff = float(np.abs(mine - cpp).max())
    print(f"episodes {len(rets)}; max |param diff| {diff:.3g} (max |param change| {np.abs(cpp - raw).max():.3g}); "
          f"obs mean diff {np.abs(stats[:15] - obs_rms.mean).max():.3g}, var diff {np.abs(stats[15:] - obs_rms.var).max():.3g}")
    return 0 if diff < 1e-3 else 1


if __name__ == "__main__":
    sys.exit(main())
