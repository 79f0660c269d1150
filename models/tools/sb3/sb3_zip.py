"""Reads a Stable-Baselines3 .zip without SB3, gym or gymnasium, and without
running any pickle code (shared/spec/sb3_format.md sections 1 and 5).

read_sb3_zip(path) -> Sb3File. Every problem raises ImportFailure with one
line naming the part of the file.
"""
import base64
import binascii
import io
import json
import re
import zipfile

import numpy
import torch

import safe_pickle
import torch_scan
from import_errors import ImportFailure


MAX_MEMBER_BYTES = 1 << 30  # what is read of a member is held in memory


class Box:
    def __init__(self, low, high):
        self.low = numpy.asarray(low, dtype=numpy.float64).reshape(-1)
        self.high = numpy.asarray(high, dtype=numpy.float64).reshape(-1)

    @property
    def size(self):
        return int(self.low.size)


class Sb3File:
    """What the importer needs: the JSON data, the policy state dict, spaces."""

    def __init__(self):
        self.data = {}
        self.state = {}          # policy state dict: name -> float32 tensor
        self.version = ""        # _stable_baselines3_version, or a note for old files
        self.policy_class = ""   # e.g. stable_baselines3.common.policies.ActorCriticPolicy
        self.obs_space = None    # Box
        self.act_space = None    # Box
        self.members = []


def _unpickle_serialized(entry, part):
    if not isinstance(entry, dict) or ":serialized:" not in entry:
        raise ImportFailure("data: " + part + ": expected a serialized object")
    try:
        raw = base64.b64decode(entry[":serialized:"], validate=True)
    except (binascii.Error, ValueError, TypeError):
        raise ImportFailure("data: " + part + ": :serialized: is not base64")
    try:
        return safe_pickle.loads(raw)
    except safe_pickle.UnsafePickle as e:
        raise ImportFailure("data: " + part + ": " + str(e))
    except Exception as e:  # a damaged stream: pickle raises many kinds
        raise ImportFailure("data: " + part + ": cannot read its pickle (" + type(e).__name__ + ")")


def _space(entry, part):
    kind = entry.get(":type:", "") if isinstance(entry, dict) else ""
    m = re.search(r"'([\w.]+)'", kind)
    kind_name = m.group(1).rsplit(".", 1)[-1] if m else str(kind)
    if kind_name != "Box":
        raise ImportFailure("data: " + part + ": " + kind_name + " spaces are not supported (only Box)")
    box = _unpickle_serialized(entry, part)
    low, high = getattr(box, "low", None), getattr(box, "high", None)
    if not isinstance(low, numpy.ndarray) or not isinstance(high, numpy.ndarray) or low.shape != high.shape:
        raise ImportFailure("data: " + part + ": Box without low/high arrays")
    if low.ndim != 1:
        raise ImportFailure("data: " + part + ": Box of shape " + str(tuple(low.shape)) +
                            " is not supported (only flat vectors)")
    return Box(low, high)


def _load_state_dict(raw, member):
    torch_scan.check_torch_file(raw, member)  # before torch.load: its weights_only has known bypasses
    try:
        state = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ImportFailure(member + ": not a weights-only state dict (" + first[:200] + ")")
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise ImportFailure(member + ": expected a dict of tensors")
    return {k: v.detach().to(torch.float32) for k, v in state.items()}


def _check_ends_with_directory(path):
    """A truncated file can still hold an end-of-central-directory record: that of a
    zip stored inside it (a zip-format .pth). SB3's archive's record ends the file."""
    with open(path, "rb") as stream:
        stream.seek(0, 2)
        size = stream.tell()
        stream.seek(max(0, size - (1 << 16) - 22))
        tail = stream.read()
    at = tail.rfind(b"PK\x05\x06")
    if at < 0 or len(tail) - at < 22:
        raise ImportFailure("not a readable zip archive (no end-of-central-directory record: truncated or not a zip)")
    comment = int.from_bytes(tail[at + 20:at + 22], "little")
    offset = int.from_bytes(tail[at + 16:at + 20], "little")
    directory = int.from_bytes(tail[at + 12:at + 16], "little")
    if at + 22 + comment != len(tail) or (offset != 0xFFFFFFFF and offset + directory != size - (len(tail) - at)):
        raise ImportFailure("not a readable zip archive (its end-of-central-directory record does not end the file: "
                            "truncated or damaged)")


def read_sb3_zip(path):
    f = Sb3File()
    try:
        _check_ends_with_directory(path)
    except FileNotFoundError:
        raise ImportFailure("no such file")
    except OSError as e:
        raise ImportFailure("cannot read (" + (e.strerror or str(e)) + ")")
    try:
        archive = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise ImportFailure("no such file")
    except (zipfile.BadZipFile, OSError, EOFError) as e:
        raise ImportFailure("not a readable zip archive (" + str(e) + ")")
    with archive:
        f.members = archive.namelist()

        def read(member):
            try:
                return archive.read(member)
            except (zipfile.BadZipFile, OSError, EOFError, zipfile.LargeZipFile) as e:
                raise ImportFailure(member + ": cannot read it from the archive (" + str(e) + ")")
            except Exception as e:  # zlib.error, NotImplementedError (compression)
                raise ImportFailure(member + ": cannot read it from the archive (" + type(e).__name__ + ")")

        for info in archive.infolist():
            if info.file_size > MAX_MEMBER_BYTES:
                raise ImportFailure(info.filename + ": " + str(info.file_size) + " bytes, more than an MLP policy's " +
                                    str(MAX_MEMBER_BYTES) + " (refused)")
        for needed in ("data", "policy.pth"):
            if needed not in f.members:
                raise ImportFailure("no " + needed + " in the archive (an SB3 model .zip has data and policy.pth)")
        try:
            f.data = json.loads(read("data").decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise ImportFailure("data: not JSON (" + str(e) + ")")
        if not isinstance(f.data, dict):
            raise ImportFailure("data: expected a JSON object")
        # optimizer states are not read: they are not needed and not weights-only loadable
        f.state = _load_state_dict(read("policy.pth"), "policy.pth")
        if "_stable_baselines3_version" in f.members:
            f.version = read("_stable_baselines3_version").decode("utf-8", "replace").strip()
        else:
            f.version = "unknown, before 0.9.0 (no _stable_baselines3_version)"

    for key in ("policy_class", "observation_space", "action_space"):
        if key not in f.data:
            raise ImportFailure("data: no " + key)
    cls = _unpickle_serialized(f.data["policy_class"], "policy_class")
    f.policy_class = safe_pickle.class_name(cls)
    f.obs_space = _space(f.data["observation_space"], "observation_space")
    f.act_space = _space(f.data["action_space"], "action_space")
    return f


def policy_kwargs(data):
    """policy_kwargs as far as JSON shows them (plain, or a serialized dict's readable attributes)."""
    kw = data.get("policy_kwargs") or {}
    if not isinstance(kw, dict):
        return {}
    return {k: v for k, v in kw.items() if not k.startswith(":")}


def activation(data, default):
    """'Tanh' / 'ReLU' / ... from policy_kwargs' activation_fn ("<class 'torch.nn...ReLU'>")."""
    fn = policy_kwargs(data).get("activation_fn")
    if fn is None:
        return default
    m = re.search(r"<class '([\w.]+)'>", str(fn))
    return m.group(1).rsplit(".", 1)[-1] if m else str(fn)
