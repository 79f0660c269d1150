"""A restricted unpickler for the pickles inside Stable-Baselines3 files.

Only NumPy's array/dtype/scalar constructors and a few containers are real
callables (shared/spec/sb3_format.md section 1). Classes of SB3, gym and
gymnasium and NumPy's random-state constructors become inert records: calling
one stores nothing and runs nothing, and unpickled state lands in its
__dict__. Every other global (builtins.eval, os.system, cloudpickle's code
constructors, ...) is refused with UnsafePickle naming it; nothing from the
file is ever called.
"""
import collections
import io
import pickle

import numpy


class UnsafePickle(Exception):
    """A pickle names a global outside the allow list."""


def _numpy_module(name):
    # NumPy 2 writes numpy._core.*, NumPy 1 numpy.core.*: resolve to the installed one
    import importlib
    for candidate in (name, name.replace("numpy._core", "numpy.core"), name.replace("numpy.core", "numpy._core")):
        try:
            return importlib.import_module(candidate)
        except ImportError:
            continue
    raise UnsafePickle("unexpected class " + name)


_NUMPY_CALLABLES = {
    ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy.core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
    ("numpy.core.numeric", "_frombuffer"),
}
def _latin1_encode(text, encoding="latin1"):
    # protocol 2 writes bytes as _codecs.encode(str, 'latin1'); no other codec is accepted
    if encoding not in ("latin1", "latin-1") or not isinstance(text, str):
        raise UnsafePickle("unexpected _codecs.encode(..., %r)" % (encoding,))
    return text.encode("latin1")


_CONTAINERS = {
    ("_codecs", "encode"): _latin1_encode,
    ("collections", "deque"): collections.deque,
    ("collections", "OrderedDict"): collections.OrderedDict,
    ("builtins", "set"): set,
}
# classes that are only ever data here: mapped to inert records
_INERT_PREFIXES = ("stable_baselines3.", "gym.spaces.", "gymnasium.spaces.", "torch.nn.modules.activation")
_INERT_NAMES = {("numpy.random._pickle", "__randomstate_ctor"), ("numpy.random._pickle", "__generator_ctor"),
                ("numpy.random._pickle", "__bit_generator_ctor"), ("torch", "device")}


class Inert:
    """A stand-in for a class of SB3, gym or gymnasium: holds state, runs nothing."""
    sb3_class = "?"

    def __new__(cls, *args, **kwargs):
        return object.__new__(cls)

    def __init__(self, *args, **kwargs):
        pass

    def __setstate__(self, state):
        # BUILD: a dict, or (dict, slot dict) for classes with __slots__
        if isinstance(state, tuple) and len(state) == 2:
            for part in state:
                if isinstance(part, dict):
                    self.__dict__.update(part)
        elif isinstance(state, dict):
            self.__dict__.update(state)


_inert_classes = {}


def _inert(module, name):
    key = module + "." + name
    if key not in _inert_classes:
        _inert_classes[key] = type(name, (Inert,), {"sb3_class": key, "__module__": "sb3_inert"})
    return _inert_classes[key]


class RestrictedUnpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module == "__builtin__":  # protocol 2 names Python 2's module
            module = "builtins"
        canonical = module.replace("numpy._core", "numpy.core")
        if (canonical, name) in _NUMPY_CALLABLES:
            return getattr(_numpy_module(module) if module != "numpy" else numpy, name)
        if (module, name) in _CONTAINERS:
            return _CONTAINERS[(module, name)]
        if (module, name) in _INERT_NAMES or (module + ".").startswith(_INERT_PREFIXES) or \
                module.startswith(_INERT_PREFIXES):
            return _inert(module, name)
        raise UnsafePickle("unexpected class " + module + "." + name)

    def persistent_load(self, pid):
        raise UnsafePickle("unexpected persistent id in pickle")


def loads(data):
    """Unpickles bytes with the restricted unpickler. Raises UnsafePickle or
    pickle.UnpicklingError (or another Exception for a damaged stream)."""
    return RestrictedUnpickler(io.BytesIO(data)).load()


def class_name(obj):
    """'stable_baselines3.common.policies.ActorCriticPolicy' for an inert class or record."""
    if isinstance(obj, type) and issubclass(obj, Inert):
        return obj.sb3_class
    if isinstance(obj, Inert):
        return type(obj).sb3_class
    return type(obj).__module__ + "." + type(obj).__name__
