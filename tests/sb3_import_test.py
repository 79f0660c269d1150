#!/usr/bin/python3
"""symx import sb3 on real Stable-Baselines3 files (tests/data/sb3, see its
ATTRIBUTION.md), through the real symx binary.

Every imported value/act/q is checked against a forward pass written here in
NumPy from the raw state dict (and, for the A2C, VecNormalize's statistics
read by this file's own unpickler), on thousands of observations. Hostile
files (pickles calling os.system/builtins.eval, a pickled policy.pth, a
truncated zip, ...) must give one line naming the part, a non-zero status,
no output file, and must run nothing.

  sb3_import_test.py SYMX_BINARY DATA_DIR      (ctest -R Sb3Import)
"""
import base64
import collections
import hashlib
import io
import json
import os
import pickle
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest
import zipfile

import numpy as np
import torch

SYMX = DATA = None
PPO_ZIP = "rl_reach_widowx_reach-v1_ppo_sb3-0.10.0a.zip"
A2C_ZIP = "rl_zoo_a2c_Pendulum-v1/Pendulum-v1.zip"
A2C_VN = "rl_zoo_a2c_Pendulum-v1/vecnormalize.pkl"
SAC_ZIP = "rl_zoo_sac_Pendulum-v1/Pendulum-v1.zip"
TOL = 1e-5


def data(name):
    return os.path.join(DATA, name)


def state_dict(zip_path):
    with zipfile.ZipFile(zip_path) as z:
        sd = torch.load(io.BytesIO(z.read("policy.pth")), map_location="cpu", weights_only=True)
    return {k: v.double().numpy() for k, v in sd.items()}


class _Record:
    def __init__(self, *args):
        pass

    def __setstate__(self, state):
        self.__dict__.update(state)


class _TestUnpickler(pickle.Unpickler):
    """This test's own reader of the (trusted, fixed) VecNormalize fixture."""

    def find_class(self, module, name):
        if module.startswith("numpy") and not module.startswith("numpy.random"):
            return super().find_class(module, name)
        if module.startswith(("stable_baselines3", "gym", "numpy.random")):
            return _Record
        raise pickle.UnpicklingError(module + "." + name)


def vecnormalize_stats(path):
    with open(path, "rb") as f:
        vn = _TestUnpickler(f).load()
    return vn.obs_rms.mean, vn.obs_rms.var, vn.epsilon, vn.clip_obs


def linear(x, sd, prefix):
    return x @ sd[prefix + "weight"].T + sd[prefix + "bias"]


def close(test, got, want, what):
    got, want = np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64)
    test.assertEqual(got.shape, want.shape, what)
    # relative to the output's scale: float32 sums of terms ~100 that cancel to ~1 (Q) are good to ~2e-5 only
    err = np.max(np.abs(got - want)) / max(1.0, float(np.max(np.abs(want))))
    test.assertLess(err, TOL, "%s: max difference %g of the output's scale" % (what, err))


def pendulum_obs(n, rng):
    theta = rng.uniform(-np.pi, np.pi, n)
    w = rng.uniform(-8, 8, n) * np.where(rng.random(n) < 0.1, 8.0, 1.0)  # some far out: clip_obs acts
    return np.stack([np.cos(theta), np.sin(theta), w], axis=1).astype(np.float32)


def run(*args):
    p = subprocess.run([SYMX, "import", "sb3"] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def pstr(s):
    b = s.encode()
    return b"X" + struct.pack("<I", len(b)) + b


def write_zip(path, members):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as z:
        for name, raw in members.items():
            z.writestr(name, raw)


def zip_members(path):
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist()}


def torch_bytes(obj):
    b = io.BytesIO()
    torch.save(obj, b)
    return b.getvalue()


class Sb3Import(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="symx_sb3_")
        self.rng = np.random.default_rng(7)

    def tearDown(self):
        shutil.rmtree(self.dir)

    def imported(self, zip_path, *extra):
        out = os.path.join(self.dir, "m.pt")
        rc, stdout, stderr = run(zip_path, "-o", out, *extra)
        self.assertEqual(rc, 0, stderr)
        self.assertEqual(stderr, "")
        self.assertIn("m.pt: ", stdout)
        def no_constants(name):  # strict JSON: no NaN or Infinity
            raise AssertionError("m.json holds " + name)
        with open(os.path.join(self.dir, "m.json")) as f:
            return torch.jit.load(out), json.load(f, parse_constant=no_constants)

    def refused(self, zip_path, expected, *extra, status=1):
        """one line containing `expected`, the status, and no file written at all"""
        out = os.path.join(self.dir, "out", "bad.pt")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        rc, stdout, stderr = run(zip_path, "-o", out, *extra)
        self.assertEqual(rc, status, stderr)
        self.assertEqual(stderr.count("\n"), 1, stderr)
        self.assertTrue(stderr.startswith("symx import sb3: "), stderr)
        self.assertIn(expected, stderr)
        self.assertEqual(os.listdir(os.path.dirname(out)), [])
        return stderr

    # --- the real files, against NumPy ---

    def test_a2c_with_vecnormalize_matches_numpy(self):
        model, side = self.imported(data(A2C_ZIP), "--vecnormalize", data(A2C_VN))
        sd = state_dict(data(A2C_ZIP))
        mean, var, eps, clip = vecnormalize_stats(data(A2C_VN))
        obs = pendulum_obs(4000, self.rng)
        f = np.clip((obs.astype(np.float64) - mean) / np.sqrt(var + eps), -clip, clip).astype(np.float32).astype(np.float64)
        self.assertTrue(np.any(np.abs(f) >= clip), "some observations must hit clip_obs")
        pi = np.tanh(linear(np.tanh(linear(f, sd, "mlp_extractor.policy_net.0.")), sd, "mlp_extractor.policy_net.2."))
        vf = np.tanh(linear(np.tanh(linear(f, sd, "mlp_extractor.value_net.0.")), sd, "mlp_extractor.value_net.2."))
        t = torch.from_numpy(obs)
        close(self, model.act(t).numpy(), linear(pi, sd, "action_net."), "A2C act")
        close(self, model.value(t).numpy(), linear(vf, sd, "value_net.")[:, 0], "A2C value")
        close(self, model(t).numpy(), linear(pi, sd, "action_net."), "A2C forward")
        self.assertFalse(hasattr(model, "q"))
        self.assertEqual(side["algorithm"], "A2C")
        self.assertEqual(side["sb3_version"], "2.4.0a11")
        self.assertEqual((side["obs_dim"], side["act_dim"]), (3, 1))
        self.assertEqual(side["activation"], "Tanh")
        self.assertEqual(side["net_arch"], {"shared": [], "pi": [64, 64], "vf": [64, 64]})
        self.assertTrue(side["use_sde"])
        self.assertFalse(side["squash_output"])
        self.assertFalse(side["q"])
        with open(data(A2C_ZIP), "rb") as z, open(data(A2C_VN), "rb") as v:
            self.assertEqual(side["source_sha256"], hashlib.sha256(z.read()).hexdigest())
            self.assertEqual(side["normalization"]["source_sha256"], hashlib.sha256(v.read()).hexdigest())
        n = side["normalization"]
        self.assertEqual((n["epsilon"], n["clip_obs"], n["norm_obs"]), (1e-8, 10.0, True))
        np.testing.assert_array_equal(n["mean"], mean)
        np.testing.assert_array_equal(n["var"], var)
        self.assertEqual((side["action_low"], side["action_high"]), ([-2.0], [2.0]))

    def test_a2c_without_vecnormalize_sees_raw_observations(self):
        model, side = self.imported(data(A2C_ZIP))
        sd = state_dict(data(A2C_ZIP))
        obs = pendulum_obs(500, self.rng)
        pi = np.tanh(linear(np.tanh(linear(obs.astype(np.float64), sd, "mlp_extractor.policy_net.0.")), sd,
                            "mlp_extractor.policy_net.2."))
        close(self, model.act(torch.from_numpy(obs)).numpy(), linear(pi, sd, "action_net."), "A2C raw act")
        self.assertIsNone(side["normalization"])

    def test_sac_gsde_matches_numpy_with_twin_q(self):
        model, side = self.imported(data(SAC_ZIP))
        sd = state_dict(data(SAC_ZIP))
        obs = pendulum_obs(4000, self.rng)
        x = obs.astype(np.float64)
        relu = lambda v: np.maximum(v, 0.0)  # noqa: E731
        latent = relu(linear(relu(linear(x, sd, "actor.latent_pi.0.")), sd, "actor.latent_pi.2."))
        scaled = np.tanh(np.clip(linear(latent, sd, "actor.mu.0."), -2.0, 2.0))  # gSDE: Hardtanh(+-2), then tanh
        low, high = -2.0, 2.0
        act = low + 0.5 * (scaled + 1.0) * (high - low)

        def qmin(o, a_scaled):
            z = np.concatenate([o, a_scaled], axis=1)
            qs = []
            for i in (0, 1):
                p = "critic.qf%d." % i
                qs.append(linear(relu(linear(relu(linear(z, sd, p + "0.")), sd, p + "2.")), sd, p + "4.")[:, 0])
            return np.minimum(qs[0], qs[1])

        t = torch.from_numpy(obs)
        close(self, model.act(t).numpy(), act, "SAC act")
        close(self, model.value(t).numpy(), qmin(x, scaled), "SAC value = min Q(obs, act(obs))")
        other = self.rng.uniform(-2, 2, (4000, 1)).astype(np.float32)
        close(self, model.q(t, torch.from_numpy(other)).numpy(), qmin(x, other.astype(np.float64) / 2.0), "SAC q")
        self.assertEqual(side["algorithm"], "SAC")
        self.assertIn("before 0.9.0", side["sb3_version"])
        self.assertEqual(side["activation"], "ReLU")
        self.assertEqual(side["net_arch"], {"actor": [64, 64], "critic": [64, 64], "n_critics": 2})
        self.assertTrue(side["q"])
        self.assertIn("q", side["methods"])
        self.assertEqual(side["gsde_clip_mean"], 2.0)
        self.assertIn("min", side["value"])

    def test_rl_reach_ppo_0_10_matches_numpy(self):
        model, side = self.imported(data(PPO_ZIP))
        sd = state_dict(data(PPO_ZIP))
        obs = (self.rng.normal(size=(3000, 9)) * 0.5).astype(np.float32)
        x = obs.astype(np.float64)
        pi = np.tanh(linear(np.tanh(linear(x, sd, "mlp_extractor.policy_net.0.")), sd, "mlp_extractor.policy_net.2."))
        vf = np.tanh(linear(np.tanh(linear(x, sd, "mlp_extractor.value_net.0.")), sd, "mlp_extractor.value_net.2."))
        t = torch.from_numpy(obs)
        act = model.act(t).numpy()
        close(self, act, linear(pi, sd, "action_net."), "PPO act")
        close(self, model.value(t).numpy(), linear(vf, sd, "value_net.")[:, 0], "PPO value")
        self.assertGreater(np.abs(act).max(), 0.0167, "act is not clipped to the SB3 bounds (+-0.0167)")
        self.assertEqual(side["algorithm"], "PPO")
        self.assertEqual(side["sb3_version"], "0.10.0")
        self.assertEqual((side["obs_dim"], side["act_dim"]), (9, 6))
        self.assertEqual(side["net_arch"], {"shared": [], "pi": [64, 64], "vf": [64, 64]})
        self.assertFalse(side["use_sde"])
        self.assertAlmostEqual(side["action_high"][0], 0.016666668, places=7)  # exact, from the pickle

    # --- SB3-layout files built here: shared layers, TD3, DDPG ---

    def test_shared_layers_and_relu_from_the_keys(self):
        m = zip_members(data(PPO_ZIP))
        g = torch.Generator().manual_seed(3)
        r = lambda *s: torch.randn(*s, generator=g) * 0.3  # noqa: E731
        sd = {"log_std": torch.zeros(6), "mlp_extractor.shared_net.0.weight": r(32, 9), "mlp_extractor.shared_net.0.bias": r(32),
              "mlp_extractor.policy_net.0.weight": r(16, 32), "mlp_extractor.policy_net.0.bias": r(16),
              "mlp_extractor.value_net.0.weight": r(8, 32), "mlp_extractor.value_net.0.bias": r(8),
              "action_net.weight": r(6, 16), "action_net.bias": r(6), "value_net.weight": r(1, 8), "value_net.bias": r(1)}
        d = json.loads(m["data"])
        d["policy_kwargs"] = {":type:": "<class 'dict'>", ":serialized:": "",
                              "activation_fn": "<class 'torch.nn.modules.activation.ReLU'>", "net_arch": [32, {"pi": [16], "vf": [8]}]}
        m["data"], m["policy.pth"] = json.dumps(d).encode(), torch_bytes(sd)
        path = os.path.join(self.dir, "shared.zip")
        write_zip(path, m)
        model, side = self.imported(path)
        s = {k: v.double().numpy() for k, v in sd.items()}
        obs = self.rng.normal(size=(1000, 9)).astype(np.float32)
        h = np.maximum(linear(obs.astype(np.float64), s, "mlp_extractor.shared_net.0."), 0)
        t = torch.from_numpy(obs)
        close(self, model.act(t).numpy(), linear(np.maximum(linear(h, s, "mlp_extractor.policy_net.0."), 0), s, "action_net."), "shared act")
        close(self, model.value(t).numpy(), linear(np.maximum(linear(h, s, "mlp_extractor.value_net.0."), 0), s, "value_net.")[:, 0], "shared value")
        self.assertEqual(side["net_arch"], {"shared": [32], "pi": [16], "vf": [8]})
        self.assertEqual(side["activation"], "ReLU")

    def test_old_gsde_feature_extractor_does_not_change_the_action(self):
        m = zip_members(data(PPO_ZIP))
        sd = torch.load(io.BytesIO(m["policy.pth"]), map_location="cpu", weights_only=True)
        plain = {k: v.double().numpy() for k, v in sd.items()}
        sd["sde_features_extractor.0.weight"], sd["sde_features_extractor.0.bias"] = torch.ones(8, 9), torch.ones(8)
        sd["log_std"] = torch.zeros(8, 6)
        m["policy.pth"] = torch_bytes(sd)
        path = os.path.join(self.dir, "sde.zip")
        write_zip(path, m)
        model, side = self.imported(path)
        obs = self.rng.normal(size=(500, 9)).astype(np.float32)
        pi = np.tanh(linear(np.tanh(linear(obs.astype(np.float64), plain, "mlp_extractor.policy_net.0.")), plain,
                            "mlp_extractor.policy_net.2."))
        close(self, model.act(torch.from_numpy(obs)).numpy(), linear(pi, plain, "action_net."), "gSDE act = mean")
        self.assertTrue(side["use_sde"])

    def td3_zip(self, n_critics, ddpg):
        m = zip_members(data(SAC_ZIP))
        g = torch.Generator().manual_seed(5)
        r = lambda *s: torch.randn(*s, generator=g) * 0.4  # noqa: E731
        sd = {}
        for net in ("actor", "actor_target"):
            for i, (o, n) in enumerate([(16, 3), (16, 16), (1, 16)]):
                sd["%s.mu.%d.weight" % (net, 2 * i)], sd["%s.mu.%d.bias" % (net, 2 * i)] = r(o, n), r(o)
        for net in ("critic", "critic_target"):
            for q in range(n_critics):
                for i, (o, n) in enumerate([(16, 4), (16, 16), (1, 16)]):
                    sd["%s.qf%d.%d.weight" % (net, q, 2 * i)], sd["%s.qf%d.%d.bias" % (net, q, 2 * i)] = r(o, n), r(o)
        d = json.loads(m["data"])
        d["policy_class"] = {":type:": "<class 'abc.ABCMeta'>", ":serialized:": base64.b64encode(
            b"\x80\x04cstable_baselines3.td3.policies\nTD3Policy\n.").decode()}
        d["policy_kwargs"], d["use_sde"] = {"n_critics": n_critics}, False
        d["policy_delay"], d["target_noise_clip"] = (1, 0.0) if ddpg else (2, 0.5)
        m = {"data": json.dumps(d).encode(), "policy.pth": torch_bytes(sd), "_stable_baselines3_version": b"1.0rc0"}
        path = os.path.join(self.dir, "td3.zip")
        write_zip(path, m)
        return path, {k: v.double().numpy() for k, v in sd.items()}

    def check_td3(self, n_critics, ddpg):
        path, s = self.td3_zip(n_critics, ddpg)
        model, side = self.imported(path)
        obs = pendulum_obs(1000, self.rng)
        x = obs.astype(np.float64)
        relu = lambda v: np.maximum(v, 0.0)  # noqa: E731
        scaled = np.tanh(linear(relu(linear(relu(linear(x, s, "actor.mu.0.")), s, "actor.mu.2.")), s, "actor.mu.4."))
        t = torch.from_numpy(obs)
        close(self, model.act(t).numpy(), 2.0 * scaled, "TD3 act")
        z = np.concatenate([x, scaled], axis=1)
        qs = [linear(relu(linear(relu(linear(z, s, "critic.qf%d.0." % q)), s, "critic.qf%d.2." % q)), s, "critic.qf%d.4." % q)[:, 0]
              for q in range(n_critics)]
        close(self, model.value(t).numpy(), np.min(qs, axis=0), "TD3 value")
        self.assertEqual(side["algorithm"], "DDPG" if ddpg else "TD3")
        self.assertEqual(side["net_arch"], {"actor": [16, 16], "critic": [16, 16], "n_critics": n_critics})

    def test_td3_twin_critics(self):
        self.check_td3(2, False)

    def test_ddpg_one_critic(self):
        self.check_td3(1, True)

    # --- hostile and broken files ---

    def evil_vecnormalize(self, global_line, argument,
                          top=b"stable_baselines3.common.vec_env.vec_normalize\nVecNormalize"):
        """A VecNormalize-like pickle whose obs_rms is the call global(argument)."""
        raw = (b"\x80\x02c" + top + b"\n)\x81}" +
               pstr("obs_rms") + b"c" + global_line + b"\n" + pstr(argument) + b"\x85Rsb.")
        path = os.path.join(self.dir, "evil_vecnormalize.pkl")
        with open(path, "wb") as f:
            f.write(raw)
        return path

    def test_pickle_calling_os_system_or_eval_is_refused_and_runs_nothing(self):
        marker = os.path.join(self.dir, "pwned")
        for global_line, argument, cls in [
                (b"os\nsystem", "touch " + marker, "os.system"),
                (b"posix\nsystem", "touch " + marker, "posix.system"),
                (b"builtins\neval", "open(%r, 'w')" % marker, "builtins.eval"),
                (b"builtins\nexec", "open(%r, 'w')" % marker, "builtins.exec"),
                (b"subprocess\ncall", "touch " + marker, "subprocess.call")]:
            with self.subTest(cls=cls):
                evil = self.evil_vecnormalize(global_line, argument)
                self.refused(data(A2C_ZIP), "evil_vecnormalize.pkl: unexpected class " + cls, "--vecnormalize", evil)
                self.assertFalse(os.path.exists(marker), "the pickle ran " + cls)
        # the same pickle, unrestricted (with an importable outer class), creates the marker:
        # the test can fail
        with open(self.evil_vecnormalize(b"os\nsystem", "touch " + marker, b"types\nSimpleNamespace"), "rb") as f:
            pickle.loads(f.read())
        self.assertTrue(os.path.exists(marker))

    def test_restricted_unpickler_reads_data_of_every_protocol_and_refuses_code(self):
        sys.path.insert(0, os.path.join(os.path.dirname(SYMX), "..", "share", "symx", "sb3"))  # the installed script's
        import safe_pickle
        value = {"x": np.arange(5.0), "s": {1, 2}, "f": np.float64(3), "q": collections.deque([1]),
                 "o": collections.OrderedDict(a=1), "b": b"\x00\xff"}
        for proto in range(0, pickle.HIGHEST_PROTOCOL + 1):
            with self.subTest(protocol=proto):
                got = safe_pickle.loads(pickle.dumps(value, protocol=proto))
                np.testing.assert_array_equal(got["x"], value["x"])
                self.assertEqual((got["s"], got["f"], got["q"], got["o"], got["b"]),
                                 (value["s"], value["f"], value["q"], value["o"], value["b"]))
        marker = os.path.join(self.dir, "pwned")
        for evil, cls in [(b"c__builtin__\neval\n(S'open(%r, \"w\")'\ntR." % marker.encode(), "builtins.eval"),
                          (b"cos\nsystem\n(S'touch %s'\ntR." % marker.encode(), "os.system"),
                          (b"ccopyreg\n_reconstructor\n.", "copyreg._reconstructor"),
                          (b"ccloudpickle.cloudpickle\n_make_function\n.", "cloudpickle.cloudpickle._make_function")]:
            with self.subTest(cls=cls):
                with self.assertRaisesRegex(safe_pickle.UnsafePickle, "unexpected class " + re.escape(cls)):
                    safe_pickle.loads(evil)
        with self.assertRaisesRegex(safe_pickle.UnsafePickle, "rot13"):
            safe_pickle.loads(b"c_codecs\nencode\n(S'x'\nS'rot13'\ntR.")
        self.assertFalse(os.path.exists(marker))
        with open(data(A2C_VN), "rb") as f:
            vn = safe_pickle.loads(f.read())
        self.assertEqual(safe_pickle.class_name(vn), "stable_baselines3.common.vec_env.vec_normalize.VecNormalize")
        self.assertEqual(safe_pickle.class_name(vn.observation_space), "gymnasium.spaces.box.Box")
        np.testing.assert_array_equal(vn.observation_space.high, np.array([1, 1, 8], dtype=np.float32))

    def test_serialized_space_calling_os_system_is_refused(self):
        marker = os.path.join(self.dir, "pwned")
        m = zip_members(data(PPO_ZIP))
        d = json.loads(m["data"])
        d["observation_space"][":serialized:"] = base64.b64encode(
            b"\x80\x02cos\nsystem\n" + pstr("touch " + marker) + b"\x85R.").decode()
        m["data"] = json.dumps(d).encode()
        path = os.path.join(self.dir, "evil.zip")
        write_zip(path, m)
        self.refused(path, "evil.zip: data: observation_space: unexpected class os.system")
        self.assertFalse(os.path.exists(marker))

    def test_policy_pth_with_code_is_refused(self):
        marker = os.path.join(self.dir, "pwned")

        class Evil:
            def __reduce__(self):
                return (os.system, ("touch " + marker,))

        for zip_format in (True, False):  # torch's zip format and the legacy one (SB3 2020 files)
            with self.subTest(zip_format=zip_format):
                m = zip_members(data(PPO_ZIP))
                b = io.BytesIO()
                torch.save({"log_std": Evil()}, b, _use_new_zipfile_serialization=zip_format)
                m["policy.pth"] = b.getvalue()
                path = os.path.join(self.dir, "evil.zip")
                write_zip(path, m)
                # refused before torch.load sees it (torch 1.13's weights_only has known bypasses)
                self.refused(path, "evil.zip: policy.pth: unexpected global posix.system")
                self.assertFalse(os.path.exists(marker))

    def test_truncated_zip(self):
        with open(data(A2C_ZIP), "rb") as f:
            raw = f.read()
        path = os.path.join(self.dir, "truncated.zip")
        with open(path, "wb") as f:
            f.write(raw[: len(raw) // 2])
        self.refused(path, "truncated.zip: not a readable zip archive")

    def test_corrupt_member(self):
        with zipfile.ZipFile(data(PPO_ZIP)) as z:
            info = z.getinfo("policy.pth")
        with open(data(PPO_ZIP), "rb") as f:
            raw = bytearray(f.read())
        raw[info.header_offset + 200] ^= 0xFF  # inside the stored policy.pth: its CRC no longer matches
        path = os.path.join(self.dir, "corrupt.zip")
        with open(path, "wb") as f:
            f.write(raw)
        self.refused(path, "corrupt.zip: policy.pth: cannot read it from the archive")

    def test_zip_without_policy(self):
        m = zip_members(data(PPO_ZIP))
        del m["policy.pth"]
        path = os.path.join(self.dir, "nopolicy.zip")
        write_zip(path, m)
        self.refused(path, "nopolicy.zip: no policy.pth in the archive")

    def test_unsupported_policy_class(self):
        m = zip_members(data(SAC_ZIP))
        d = json.loads(m["data"])
        d["policy_class"][":serialized:"] = base64.b64encode(b"\x80\x04cstable_baselines3.sac.policies\nMultiInputPolicy\n.").decode()
        m["data"] = json.dumps(d).encode()
        path = os.path.join(self.dir, "multi.zip")
        write_zip(path, m)
        self.refused(path, "multi.zip: policy class MultiInputPolicy is not supported")

    def test_unexpected_key_is_not_dropped(self):
        m = zip_members(data(PPO_ZIP))
        sd = torch.load(io.BytesIO(m["policy.pth"]), map_location="cpu", weights_only=True)
        sd["features_extractor.cnn.0.weight"] = torch.zeros(3, 3)
        m["policy.pth"] = torch_bytes(sd)
        path = os.path.join(self.dir, "cnn.zip")
        write_zip(path, m)
        self.refused(path, "cnn.zip: policy.pth: unexpected key features_extractor.cnn.0.weight")

    def test_vecnormalize_of_another_size(self):
        self.refused(data(PPO_ZIP), "vecnormalize.pkl: obs_rms.mean has 3 entries, the model has 9 observations",
                     "--vecnormalize", data(A2C_VN))

    def test_missing_file(self):
        self.refused(os.path.join(self.dir, "none.zip"), "none.zip: no such file")

    def test_failure_keeps_an_existing_output(self):
        out = os.path.join(self.dir, "keep.pt")
        with open(out, "w") as f:
            f.write("old")
        rc, _, err = run(os.path.join(self.dir, "none.zip"), "-o", out)
        self.assertEqual(rc, 1, err)
        with open(out) as f:
            self.assertEqual(f.read(), "old")
        self.assertEqual(sorted(os.listdir(self.dir)), ["keep.pt"])

    def test_usage_errors(self):
        for args, expected in [([data(PPO_ZIP)], "--output is required"),
                               ([data(PPO_ZIP), "-o", os.path.join(self.dir, "x.onnx")], "--output: expected a .pt file name"),
                               ([data(PPO_ZIP), "-o", os.path.join(self.dir, "x.pt"), "--vecnormalize", ""], "--vecnormalize: expected")]:
            with self.subTest(args=args):
                rc, _, err = run(*args)
                self.assertEqual(rc, 2, err)
                self.assertEqual(err.count("\n"), 1, err)
                self.assertIn(expected, err)
        self.assertEqual(os.listdir(self.dir), [])


if __name__ == "__main__":
    SYMX, DATA = sys.argv[1], sys.argv[2]
    torch.set_num_threads(1)
    unittest.main(argv=sys.argv[:1] + sys.argv[3:], verbosity=2)
