#!/usr/bin/python3
"""symx import sb3: a Stable-Baselines3 .zip (and its VecNormalize pickle) as a
TorchScript model in symx's contract (docs/models.md), plus a JSON sidecar.

  import_sb3.py MODEL.zip [--vecnormalize FILE] -o OUT.pt

Needs python3-torch and python3-numpy only (no SB3, gym or gymnasium). Never
runs a pickle from the files: data is JSON, policy.pth is loaded weights-only,
pickles go through safe_pickle's allow list. Any failure is one line on
stderr, exit status 1, and no output file (temporary files + rename).
"""
import argparse
import hashlib
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # run with python3 -I

try:
    import numpy  # noqa: E402
    import torch  # noqa: E402
except ImportError as e:
    print(sys.executable + " has no module " + str(e.name) +
          ": install Debian's python3-torch and python3-numpy (scripts/setup.sh)", file=sys.stderr)
    sys.exit(1)

from networks import Normalizer  # noqa: E402
from policies import actor_critic, actor_q, algorithm  # noqa: E402
from sb3_zip import ImportFailure, read_sb3_zip  # noqa: E402
from vecnormalize import read_vecnormalize  # noqa: E402

IMPORTER_VERSION = "1.0.0"
UMASK = os.umask(0o22)
os.umask(UMASK)


class Usage(Exception):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise Usage(message)


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def build(model_path, vn_path):
    """(scripted module, sidecar dict); ImportFailure with its file in the message."""
    try:
        f = read_sb3_zip(model_path)
        algo = algorithm(f)
    except ImportFailure as e:
        raise ImportFailure(model_path + ": " + str(e))
    obs_dim, act_dim = f.obs_space.size, f.act_space.size
    norm_facts = None
    if vn_path is not None:
        label = vn_path
        vn = read_vecnormalize(vn_path, label, obs_dim)
        norm = Normalizer(vn["mean"], vn["var"], vn["epsilon"], vn["clip_obs"], vn["norm_obs"])
        norm_facts = {"source": os.path.basename(vn_path), "source_sha256": sha256(vn_path),
                      "norm_obs": vn["norm_obs"], "epsilon": vn["epsilon"], "clip_obs": vn["clip_obs"],
                      "count": vn["count"], "mean": vn["mean"].tolist(), "var": vn["var"].tolist(),
                      "formula": "clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs), float64, then float32"}
    else:
        norm = Normalizer(numpy.zeros(obs_dim), numpy.ones(obs_dim), 1e-8, 10.0, False)
    try:
        module, facts = actor_critic(f, norm) if algo in ("A2C", "PPO") else actor_q(f, norm, algo)
    except ImportFailure as e:
        raise ImportFailure(model_path + ": " + str(e))
    module.eval()
    for p in module.parameters():
        p.requires_grad_(False)  # an inference model
    try:
        scripted = torch.jit.script(module)
    except Exception as e:  # a bug here, not in the file
        raise ImportFailure(model_path + ": cannot script the model (" + str(e).splitlines()[0] + ")")
    sidecar = {
        "importer": "symx import sb3",
        "importer_version": IMPORTER_VERSION,
        "source": os.path.basename(model_path),
        "source_sha256": sha256(model_path),
        "algorithm": algo,
        "policy_class": f.policy_class,
        "sb3_version": f.version,
        "obs_dim": obs_dim,
        "act_dim": act_dim,
        "observation_low": json_bounds(f.obs_space.low),
        "observation_high": json_bounds(f.obs_space.high),
        "action_low": json_bounds(f.act_space.low),
        "action_high": json_bounds(f.act_space.high),
    }
    sidecar.update(facts)
    sidecar["normalization"] = norm_facts
    sidecar["methods"] = ["value", "act", "forward"] + (["q"] if facts["q"] else [])
    return scripted, sidecar


def json_bounds(values):
    """Space bounds as strict JSON: an unbounded side (+-inf) is null."""
    return [float(v) if math.isfinite(v) else None for v in values.tolist()]


def check(scripted, sidecar):
    """The file's methods give finite numbers of the contract's shapes."""
    obs = torch.zeros(2, sidecar["obs_dim"])
    a, v = scripted.act(obs), scripted.value(obs)
    if tuple(a.shape) != (2, sidecar["act_dim"]) or tuple(v.shape) != (2,) or \
            not bool(torch.isfinite(a).all()) or not bool(torch.isfinite(v).all()):
        raise ImportFailure(sidecar["source"] + ": the imported model gives non-finite or misshaped outputs on zeros")


def write_atomically(out_path, scripted, sidecar):
    json_path = os.path.splitext(out_path)[0] + ".json"
    folder = os.path.dirname(os.path.abspath(out_path))
    if not os.path.isdir(folder):
        raise ImportFailure(out_path + ": no such folder " + folder)
    temps = []
    try:
        for suffix in (".pt", ".json"):
            fd, tmp = tempfile.mkstemp(prefix=".sb3_import_", suffix=suffix, dir=folder)
            os.close(fd)
            temps.append(tmp)
            os.chmod(tmp, 0o666 & ~UMASK)  # mkstemp makes 0600; the files are ordinary outputs
        torch.jit.save(scripted, temps[0])
        torch.jit.load(temps[0])  # it reads back
        with open(temps[1], "w") as stream:
            json.dump(sidecar, stream, indent=2, allow_nan=False)  # strict JSON
            stream.write("\n")
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temps[0], out_path)
        os.replace(temps[1], json_path)
    except OSError as e:
        raise ImportFailure(out_path + ": cannot write (" + (e.strerror or str(e)) + ")")
    finally:
        for tmp in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return json_path


def main(argv):
    parser = Parser(prog="symx import sb3", add_help=True)
    parser.add_argument("model")
    parser.add_argument("--vecnormalize", default=None)
    parser.add_argument("-o", "--output", required=True)
    try:
        args = parser.parse_args(argv)
    except Usage as e:
        print("symx import sb3: " + str(e), file=sys.stderr)
        return 2
    if not args.output.endswith(".pt"):
        print("symx import sb3: -o: expected a .pt file name, got '" + args.output + "'", file=sys.stderr)
        return 2
    try:
        scripted, sidecar = build(args.model, args.vecnormalize)
        check(scripted, sidecar)
        json_path = write_atomically(args.output, scripted, sidecar)
    except ImportFailure as e:
        print(" ".join(str(e).split()), file=sys.stderr)
        return 1
    norm = " with VecNormalize from " + args.vecnormalize if args.vecnormalize else ""
    print("%s: %s (SB3 %s), %d observations, %d action%s%s; sidecar %s" % (
        args.output, sidecar["algorithm"], sidecar["sb3_version"], sidecar["obs_dim"], sidecar["act_dim"],
        "" if sidecar["act_dim"] == 1 else "s",
        norm, json_path))
    return 0


if __name__ == "__main__":
    torch.set_num_threads(1)
    sys.exit(main(sys.argv[1:]))
