"""From an Sb3File to a module of networks.py, per policy class
(shared/spec/sb3_format.md sections 2 and 3). Returns (module, facts for the sidecar)."""
import numpy
from torch import nn

from networks import ACTIVATIONS, Sb3ActorCritic, Sb3ActorQ, StateDict, mlp
from sb3_zip import ImportFailure, activation, policy_kwargs

SUPPORTED = ("ActorCriticPolicy", "SACPolicy", "TD3Policy")


def algorithm(f):
    name = f.policy_class.rsplit(".", 1)[-1]
    if name == "ActorCriticPolicy":
        return "PPO" if ("clip_range" in f.data or "n_epochs" in f.data) else "A2C"
    if name == "SACPolicy":
        return "SAC"
    if name == "TD3Policy":
        ddpg = f.data.get("policy_delay") == 1 and f.data.get("target_noise_clip") == 0.0
        return "DDPG" if ddpg else "TD3"
    raise ImportFailure("policy class " + name + " is not supported (supported: " + ", ".join(SUPPORTED) + ")")


def _activation(f, default):
    name = activation(f.data, default)
    if name not in ACTIVATIONS:
        raise ImportFailure("data: policy_kwargs: activation_fn " + name + " is not supported (have: " +
                            ", ".join(sorted(ACTIVATIONS)) + ")")
    return name


def _bounds(f, needed):
    low, high = f.act_space.low, f.act_space.high
    if needed and not (numpy.all(numpy.isfinite(low)) and numpy.all(numpy.isfinite(high)) and numpy.all(high > low)):
        raise ImportFailure("data: action_space: rescaling needs finite bounds with high > low, got " +
                            str(low.tolist()) + ".." + str(high.tolist()))
    # an unbounded Box is never rescaled: keep finite placeholders in the buffers
    return numpy.nan_to_num(low, posinf=3.4e38, neginf=-3.4e38), numpy.nan_to_num(high, posinf=3.4e38, neginf=-3.4e38)


def _expect_out(prefix, width, expected, what):
    if width != expected:
        raise ImportFailure("policy.pth: " + prefix + " has " + str(width) + " outputs, the " + what + " has " +
                            str(expected))


def actor_critic(f, norm):
    sd = StateDict(f.state)
    act_name = _activation(f, "Tanh")
    obs_dim, act_dim = f.obs_space.size, f.act_space.size
    shared, width, shared_arch = mlp(sd.linear_chain("mlp_extractor.shared_net."), "mlp_extractor.shared_net.",
                                     obs_dim, act_name, True)
    pi, pi_width, pi_arch = mlp(sd.linear_chain("mlp_extractor.policy_net."), "mlp_extractor.policy_net.",
                                width, act_name, True)
    vf, vf_width, vf_arch = mlp(sd.linear_chain("mlp_extractor.value_net."), "mlp_extractor.value_net.",
                                width, act_name, True)
    action_net, value_net = sd.linear("action_net."), sd.linear("value_net.")
    if action_net.in_features != pi_width:
        raise ImportFailure("policy.pth: action_net.weight has " + str(action_net.in_features) +
                            " inputs, the policy latent has " + str(pi_width))
    if value_net.in_features != vf_width or value_net.out_features != 1:
        raise ImportFailure("policy.pth: value_net.weight has shape " + str((value_net.out_features, value_net.in_features)) +
                            ", expected (1, " + str(vf_width) + ")")
    _expect_out("action_net", action_net.out_features, act_dim, "action space")
    if "log_std" not in f.state:
        raise ImportFailure("policy.pth: no log_std (only Box actions with a Gaussian policy are supported)")
    sd.use("log_std")
    use_sde = bool(f.data.get("use_sde", False)) or f.state["log_std"].dim() == 2
    squash = bool(policy_kwargs(f.data).get("squash_output", False))
    # gSDE's own latent (SB3 <= 1.6) feeds only the exploration noise, never the mean
    sd.check_all_used(ignored_prefixes=("sde_features_extractor.",))
    low, high = _bounds(f, squash)
    module = Sb3ActorCritic(norm, shared, pi, vf, action_net, value_net, squash, low, high)
    facts = {
        "activation": act_name,
        "net_arch": {"shared": shared_arch, "pi": pi_arch, "vf": vf_arch},
        "use_sde": use_sde,
        "squash_output": squash,
        "act": ("low + 0.5 (tanh(mean) + 1)(high - low)" if squash else
                "the Gaussian's mean, unclipped (SB3's predict clips it to the action space; symx clips to the task's bounds)"),
        "value": "V(obs) from value_net",
        "q": False,
    }
    return module, facts


def actor_q(f, norm, algo):
    sd = StateDict(f.state)
    sac = algo == "SAC"
    act_name = _activation(f, "ReLU")
    obs_dim, act_dim = f.obs_space.size, f.act_space.size
    kw = policy_kwargs(f.data)
    if sac:
        latent, width, actor_arch = mlp(sd.linear_chain("actor.latent_pi."), "actor.latent_pi.", obs_dim, act_name, True)
        if "actor.mu.weight" in f.state:  # plain Linear
            mu_layer = sd.linear("actor.mu.")
            mu, gsde_clip = nn.Sequential(mu_layer), None
        else:  # gSDE: Sequential(Linear, Hardtanh(-clip_mean, clip_mean))
            mu_layer = sd.linear("actor.mu.0.")
            gsde_clip = float(kw.get("clip_mean", 2.0))
            mu = nn.Sequential(mu_layer, nn.Hardtanh(-gsde_clip, gsde_clip)) if gsde_clip > 0 else nn.Sequential(mu_layer)
        if mu_layer.in_features != width:
            raise ImportFailure("policy.pth: actor.mu has " + str(mu_layer.in_features) + " inputs, the actor latent has " + str(width))
        _expect_out("actor.mu", mu_layer.out_features, act_dim, "action space")
        for key in ("actor.log_std", "actor.log_std.weight", "actor.log_std.bias"):
            sd.use(key)
        latent_module, tanh_after = latent, True
        act_text = "low + 0.5 (tanh(mu) + 1)(high - low)" if gsde_clip is None else \
            "low + 0.5 (tanh(hardtanh(mu, +-%g)) + 1)(high - low)" % gsde_clip
    else:  # TD3/DDPG: mu = Linear, act, ..., Linear, Tanh
        chain = sd.linear_chain("actor.mu.")
        if not chain:
            raise ImportFailure("policy.pth: no actor.mu.0.weight (TD3Policy actor)")
        mu, width, arch = mlp(chain, "actor.mu.", obs_dim, act_name, False)
        mu = nn.Sequential(*list(mu), nn.Tanh())
        _expect_out("actor.mu", width, act_dim, "action space")
        latent_module, tanh_after, actor_arch, gsde_clip = nn.Sequential(), False, arch[:-1], None
        act_text = "low + 0.5 (mu(obs) + 1)(high - low), mu ending in tanh"
    critics, critic_arch, i = [], None, 0
    while sd.has_prefix("critic.qf%d." % i):
        q, q_width, arch = mlp(sd.linear_chain("critic.qf%d." % i), "critic.qf%d." % i, obs_dim + act_dim, act_name, False)
        _expect_out("critic.qf%d" % i, q_width, 1, "Q value")
        critics.append(q)
        critic_arch = arch[:-1]
        i += 1
    if not critics:
        raise ImportFailure("policy.pth: no critic.qf0 (the critics)")
    # target networks are training state: not exported
    sd.check_all_used(ignored_prefixes=("critic_target.", "actor_target."))
    low, high = _bounds(f, True)
    module = Sb3ActorQ(norm, latent_module, mu, tanh_after, critics, low, high)
    facts = {
        "activation": act_name,
        "net_arch": {"actor": actor_arch, "critic": critic_arch, "n_critics": len(critics)},
        "use_sde": bool(f.data.get("use_sde", False)),
        "squash_output": True,
        "gsde_clip_mean": gsde_clip,
        "act": act_text,
        "value": "min_i Q_i(obs, act(obs)): %s estimates no V; value() is exported so that loaders requiring it accept the file" % algo,
        "q": True,
        "q_contract": "q(obs, act) = min over %d critic(s) of Q_i(normalize(obs), 2 (act - low)/(high - low) - 1), act in action-space units" % len(critics),
    }
    return module, facts
