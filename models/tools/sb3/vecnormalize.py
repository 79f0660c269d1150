"""VecNormalize's frozen observation statistics from its pickle, read with the
restricted unpickler (shared/spec/sb3_format.md section 4)."""
import numpy

import safe_pickle
from sb3_zip import ImportFailure

VEC_NORMALIZE = "stable_baselines3.common.vec_env.vec_normalize.VecNormalize"
RUNNING_MEAN_STD = "stable_baselines3.common.running_mean_std.RunningMeanStd"


def read_vecnormalize(path, label, obs_dim):
    """{'mean', 'var', 'epsilon', 'clip_obs', 'norm_obs'} of the file; ImportFailure
    'label: ...' (label: the file's name as the user gave it) on anything unexpected."""
    try:
        with open(path, "rb") as stream:
            raw = stream.read()
    except OSError as e:
        raise ImportFailure(label + ": cannot read (" + (e.strerror or str(e)) + ")")
    try:
        vn = safe_pickle.loads(raw)
    except safe_pickle.UnsafePickle as e:
        raise ImportFailure(label + ": " + str(e) + " (refused: only SB3's VecNormalize and NumPy data are read)")
    except Exception as e:
        raise ImportFailure(label + ": not a readable pickle (" + type(e).__name__ + ": " + str(e)[:120] + ")")
    if safe_pickle.class_name(vn) != VEC_NORMALIZE:
        raise ImportFailure(label + ": expected a pickled " + VEC_NORMALIZE + ", got " + safe_pickle.class_name(vn))
    state = vn.__dict__
    norm_obs = state.get("norm_obs", True)
    if not isinstance(norm_obs, bool):
        raise ImportFailure(label + ": norm_obs is not a bool")
    rms = state.get("obs_rms")
    if isinstance(rms, dict):
        raise ImportFailure(label + ": dict observations (obs_rms per key) are not supported")
    if safe_pickle.class_name(rms) != RUNNING_MEAN_STD:
        raise ImportFailure(label + ": obs_rms: expected a " + RUNNING_MEAN_STD + ", got " + safe_pickle.class_name(rms))
    mean, var = getattr(rms, "mean", None), getattr(rms, "var", None)
    for name, value in (("mean", mean), ("var", var)):
        if not isinstance(value, numpy.ndarray) or value.dtype.kind != "f":
            raise ImportFailure(label + ": obs_rms." + name + " is not a float array")
        if value.size != obs_dim:
            raise ImportFailure(label + ": obs_rms." + name + " has " + str(value.size) +
                                " entries, the model has " + str(obs_dim) + " observations")
        if not numpy.all(numpy.isfinite(value)):
            raise ImportFailure(label + ": obs_rms." + name + " is not finite")
    if numpy.any(var < 0):
        raise ImportFailure(label + ": obs_rms.var is negative")
    out = {"norm_obs": norm_obs, "mean": mean.astype(numpy.float64).reshape(-1),
           "var": var.astype(numpy.float64).reshape(-1)}
    for name, default in (("epsilon", 1e-8), ("clip_obs", 10.0)):
        value = state.get(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float, numpy.floating)) or not numpy.isfinite(value) or value < 0:
            raise ImportFailure(label + ": " + name + " is not a finite number >= 0")
        out[name] = float(value)
    out["count"] = float(getattr(rms, "count", float("nan")))
    out["norm_reward"] = bool(state.get("norm_reward", False))
    return out
