#!/usr/bin/python3
"""Round trip: shipped symx models written as Stable-Baselines3 2.x A2C files, in
SB3's layout and key names, and imported back with `symx import sb3`, act and
value as the shipped models do and run the same episodes under `symx run`.

The zip (data JSON, policy.pth with SB3's keys, pytorch_variables.pth,
policy.optimizer.pth, _stable_baselines3_version, system_info.txt) and the
vecnormalize.pkl are built here as SB3 writes them; SB3's and gymnasium's
classes are stand-ins in fake modules (sys.modules, this process only), used
only to pickle them. The importer's restricted unpickler must read them.

  sb3_round_trip_test.py SYMX_BINARY REPO_ROOT      (ctest -R Sb3RoundTrip)
"""
import base64
import collections
import csv
import io
import json
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import types
import unittest

import numpy as np
import torch

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sb3_import_test import torch_bytes, write_zip  # noqa: E402  (the importer test's helpers)

SYMX = ROOT = None
MODELS = ["models/exp1/a2c_seed000.pt", "models/exp1/a2c_seed004.pt", "models/random/a2c_seed001.pt"]
REL_TOL = 1e-6       # act/value, relative to the output's scale
RETURN_TOL = 1e-4    # episode returns under symx run


def fake_class(module, name):
    """A class named module.name, importable by pickle (fake modules in sys.modules)."""
    parts = module.split(".")
    for i in range(1, len(parts) + 1):
        sys.modules.setdefault(".".join(parts[:i]), types.ModuleType(".".join(parts[:i])))
    mod = sys.modules[module]
    if not hasattr(mod, name):
        setattr(mod, name, type(name, (), {"__module__": module, "__qualname__": name}))
    return getattr(mod, name)


def new(module, name, **state):
    obj = fake_class(module, name)()
    obj.__dict__.update(state)
    return obj


def box(low, high):
    """gymnasium 0.29's Box state, as pickled (NEWOBJ + BUILD of its __dict__)."""
    low, high = np.asarray(low, np.float32), np.asarray(high, np.float32)
    return new("gymnasium.spaces.box", "Box", dtype=np.dtype("float32"), bounded_below=np.isfinite(low),
               bounded_above=np.isfinite(high), _shape=low.shape, low=low, high=high,
               low_repr=str(low.min()) if np.all(low == low.min()) else str(low),
               high_repr=str(high.max()) if np.all(high == high.max()) else str(high), _np_random=None)


def serialized(obj, extra):
    """SB3's data_to_json entry: :type:, :serialized: (base64 pickle, protocol 5), first-level attributes."""
    entry = {":type:": str(type(obj)) if not isinstance(obj, type) else "<class 'abc.ABCMeta'>",
             ":serialized:": base64.b64encode(pickle.dumps(obj, protocol=5)).decode()}
    entry.update(extra)
    return entry


def space_json(b):
    return serialized(b, {"dtype": "float32", "bounded_below": str(b.bounded_below), "bounded_above": str(b.bounded_above),
                          "_shape": list(b._shape), "low": str(b.low), "high": str(b.high),
                          "low_repr": b.low_repr, "high_repr": b.high_repr, "_np_random": None})


def buffers(model):
    return {k: v.detach().clone() for k, v in model.named_buffers()}


def sb3_state_dict(b):
    """SB3 ActorCriticPolicy's keys, in its order; torch's Linear weights are [out, in]."""
    t = lambda w: w.t().contiguous()  # noqa: E731  the trainer stores [in, out]
    return collections.OrderedDict([
        ("log_std", b["log_std"]),
        ("mlp_extractor.policy_net.0.weight", t(b["pi_w1"])), ("mlp_extractor.policy_net.0.bias", b["pi_b1"]),
        ("mlp_extractor.policy_net.2.weight", t(b["pi_w2"])), ("mlp_extractor.policy_net.2.bias", b["pi_b2"]),
        ("mlp_extractor.value_net.0.weight", t(b["vf_w1"])), ("mlp_extractor.value_net.0.bias", b["vf_b1"]),
        ("mlp_extractor.value_net.2.weight", t(b["vf_w2"])), ("mlp_extractor.value_net.2.bias", b["vf_b2"]),
        ("action_net.weight", t(b["pi_w3"])), ("action_net.bias", b["pi_b3"]),
        ("value_net.weight", t(b["vf_w3"])), ("value_net.bias", b["vf_b3"])])


def write_sb3_a2c(model, zip_path, pkl_path):
    b = buffers(model)
    obs_dim, act_dim = b["pi_w1"].shape[0], b["pi_w3"].shape[1]
    obs_space = box(np.full(obs_dim, -np.inf), np.full(obs_dim, np.inf))
    act_space = box(np.full(act_dim, -2.0), np.full(act_dim, 2.0))
    policy_class = fake_class("stable_baselines3.common.policies", "ActorCriticPolicy")
    data = {
        "policy_class": serialized(policy_class, {
            "__module__": "stable_baselines3.common.policies",
            "__doc__": "\n    Policy class for actor-critic algorithms (has both policy and value prediction).\n",
            "__init__": "<function ActorCriticPolicy.__init__ at 0x7f0000000000>",
            "__abstractmethods__": "frozenset()", "_abc_impl": "<_abc._abc_data object at 0x7f0000000000>"}),
        "verbose": 0, "policy_kwargs": {}, "num_timesteps": 3000000, "_total_timesteps": 3000000,
        "_num_timesteps_at_start": 0, "seed": 0, "action_noise": None, "learning_rate": 0.0007,
        "tensorboard_log": None, "_episode_num": 0, "use_sde": False, "sde_sample_freq": -1,
        "_current_progress_remaining": 0.0, "_stats_window_size": 100, "_n_updates": 75000,
        "n_steps": 5, "gamma": 0.99, "gae_lambda": 1.0, "ent_coef": 0.0, "vf_coef": 0.5, "max_grad_norm": 0.5,
        "normalize_advantage": False, "observation_space": space_json(obs_space),
        "action_space": space_json(act_space), "n_envs": 8}
    sd = sb3_state_dict(b)
    params = [p.clone().requires_grad_() for p in sd.values()]
    optimizer = torch.optim.RMSprop(params, lr=7e-4, alpha=0.99, eps=1e-5)  # SB3 writes its state; never read
    write_zip(zip_path, {
        "data": json.dumps(data, indent=4).encode(),
        "pytorch_variables.pth": torch_bytes({}),
        "policy.pth": torch_bytes(sd),
        "policy.optimizer.pth": torch_bytes(optimizer.state_dict()),
        "_stable_baselines3_version": b"2.4.0",
        "system_info.txt": b"- OS: Linux\n- Python: 3.11\n- Stable-Baselines3: 2.4.0\n- PyTorch: 2.4.0\n"})
    rms = lambda mean, var: new("stable_baselines3.common.running_mean_std", "RunningMeanStd",  # noqa: E731
                                mean=mean, var=var, count=3000000.0001)
    vn = new("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize",
             num_envs=8, observation_space=obs_space, action_space=act_space, render_mode=None,
             obs_rms=rms(b["obs_mean"].numpy().astype(np.float64), b["obs_var"].numpy().astype(np.float64)),
             ret_rms=rms(np.zeros((), np.float64), np.ones((), np.float64)),
             clip_obs=float(model.clip_obs), clip_reward=10.0, norm_obs=bool(model.normalize_obs), norm_reward=True,
             norm_obs_keys=None, training=True, gamma=0.99, epsilon=float(model.epsilon),
             old_obs=np.zeros((8, obs_dim), np.float32), old_reward=np.zeros(8, np.float32))
    with open(pkl_path, "wb") as f:
        pickle.dump(vn, f, protocol=4)  # VecNormalize.save: pickle.dump with the default protocol


def rel_diff(got, want):
    got, want = got.double(), want.double()
    return float((got - want).abs().max()) / max(1.0, float(want.abs().max()))


def episodes(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {(os.path.splitext(os.path.basename(r["model"]))[0], r["policy"], int(r["episode"])): r for r in rows}


RUN_YAML = """env: {task: widowx_reach, start: fixed, episodes: 20, seed: 1000}
models:
  m: [%s]
plugins:
  - {name: reflect_y, preset: reflection}
policies:
  base: {candidates: []}
  reflection: {candidates: [reflect_y]}
output: %s
threads: 2
"""


class Sb3RoundTrip(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="symx_sb3_rt_")
        cls.shipped, cls.imported = {}, {}
        for rel in MODELS:
            stem = os.path.splitext(os.path.basename(rel))[0]
            shipped = os.path.join(cls.dir, "shipped", stem + ".pt")
            os.makedirs(os.path.dirname(shipped), exist_ok=True)
            shutil.copyfile(os.path.join(ROOT, rel), shipped)
            zip_path, pkl_path = os.path.join(cls.dir, stem + ".zip"), os.path.join(cls.dir, stem + "_vecnormalize.pkl")
            write_sb3_a2c(torch.jit.load(shipped), zip_path, pkl_path)
            out = os.path.join(cls.dir, "imported", stem + ".pt")
            os.makedirs(os.path.dirname(out), exist_ok=True)
            p = subprocess.run([SYMX, "import", "sb3", zip_path, "--vecnormalize", pkl_path, "-o", out],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=120)
            assert p.returncode == 0 and p.stderr == "", rel + ": " + p.stderr
            cls.shipped[stem], cls.imported[stem] = shipped, out

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_sidecar_says_what_was_read(self):
        for stem, out in self.imported.items():
            with open(os.path.splitext(out)[0] + ".json") as f:
                side = json.load(f)
            self.assertEqual((side["algorithm"], side["sb3_version"]), ("A2C", "2.4.0"), stem)
            self.assertEqual((side["obs_dim"], side["act_dim"]), (15, 6), stem)
            self.assertEqual(side["net_arch"], {"shared": [], "pi": [64, 64], "vf": [64, 64]}, stem)
            self.assertEqual(side["activation"], "Tanh", stem)
            n = side["normalization"]
            self.assertEqual((n["epsilon"], n["clip_obs"], n["norm_obs"]), (1e-8, 10.0, True), stem)
            shipped = buffers(torch.jit.load(self.shipped[stem]))
            np.testing.assert_array_equal(n["mean"], shipped["obs_mean"].numpy())
            np.testing.assert_array_equal(n["var"], shipped["obs_var"].numpy())

    def test_value_and_act_equal_the_shipped_models(self):
        rng = np.random.default_rng(11)
        worst = {"act": 0.0, "value": 0.0}
        for stem in self.shipped:
            a, b = torch.jit.load(self.shipped[stem]), torch.jit.load(self.imported[stem])
            mean, std = a.obs_mean.numpy(), np.sqrt(a.obs_var.numpy())
            z = rng.normal(size=(5000, mean.size)) * np.where(rng.random((5000, 1)) < 0.1, 20.0, 2.0)  # some past clip_obs
            obs = torch.from_numpy((mean + z * std).astype(np.float32))
            self.assertTrue(bool((a.normalize(obs).abs() >= a.clip_obs).any()), "some observations must hit clip_obs")
            for method in ("act", "value"):
                d = rel_diff(getattr(b, method)(obs), getattr(a, method)(obs))
                worst[method] = max(worst[method], d)
                self.assertLess(d, REL_TOL, "%s %s: max difference %g of the output's scale" % (stem, method, d))
            self.assertEqual(rel_diff(b(obs), a(obs)), rel_diff(b.act(obs), a.act(obs)))
        print("\nact/value, imported vs shipped, max relative difference: act %g, value %g" %
              (worst["act"], worst["value"]), file=sys.stderr)

    def run_symx(self, name, models):
        out = os.path.join(self.dir, "results_" + name)
        cfg = os.path.join(self.dir, name + ".yaml")
        with open(cfg, "w") as f:
            f.write(RUN_YAML % (", ".join(json.dumps(models[s]) for s in sorted(models)), json.dumps(out)))
        p = subprocess.run([SYMX, "run", cfg], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           universal_newlines=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        return episodes(os.path.join(out, "episodes.csv"))

    def test_symx_run_gives_the_same_episodes(self):
        want, got = self.run_symx("shipped", self.shipped), self.run_symx("imported", self.imported)
        self.assertEqual(len(want), len(MODELS) * 2 * 20)
        self.assertEqual(sorted(got), sorted(want))
        worst = {"return": 0.0, "min_distance": 0.0, "final_distance": 0.0, "mean_value_gap": 0.0}
        for key, w in want.items():
            g = got[key]
            self.assertEqual(g["success"], w["success"], key)
            self.assertEqual(g["seed"], w["seed"], key)
            self.assertEqual(g["wins"], w["wins"], key)  # the same view chosen as often
            for col in worst:
                worst[col] = max(worst[col], abs(float(g[col]) - float(w[col])))
            self.assertLess(abs(float(g["return"]) - float(w["return"])), RETURN_TOL, key)
            self.assertLess(abs(float(g["mean_value_gap"]) - float(w["mean_value_gap"])), RETURN_TOL, key)
        successes = sum(w["success"] in ("1", "true") for w in want.values())
        print("\nsymx run, %d episodes (%d successes), imported vs shipped, max |difference|: %s" %
              (len(want), successes, ", ".join("%s %g" % kv for kv in worst.items())), file=sys.stderr)


if __name__ == "__main__":
    SYMX, ROOT = sys.argv[1], sys.argv[2]
    torch.set_num_threads(1)
    unittest.main(argv=sys.argv[:1] + sys.argv[3:], verbosity=2)
