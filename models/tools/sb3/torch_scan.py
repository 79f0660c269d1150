"""A check of a torch.save file's pickles before torch.load(weights_only=True)
reads it: the Debian python3-torch (1.13) has known weights_only bypasses
(CVE-2025-32434, fixed in torch 2.6), so every global the pickles name must
be one a state dict needs. Nothing is unpickled here: the opcodes are read
with pickletools.
"""
import io
import pickletools
import re
import zipfile

from import_errors import ImportFailure

_ALLOWED = {("collections", "OrderedDict"), ("torch._utils", "_rebuild_tensor_v2"),
            ("torch._utils", "_rebuild_tensor"), ("torch._utils", "_rebuild_parameter")}
_STORAGE = re.compile(r"^(Float|Double|Half|BFloat16|Long|Int|Short|Char|Byte|Bool)Storage$")
_STRING_OPS = {"SHORT_BINUNICODE", "BINUNICODE", "BINUNICODE8", "UNICODE", "STRING", "BINSTRING", "SHORT_BINSTRING"}
_MEMO_GET = {"GET", "BINGET", "LONG_BINGET"}
_MEMO_PUT = {"PUT", "BINPUT", "LONG_BINPUT", "MEMOIZE"}
_REFUSED_OPS = {"EXT1", "EXT2", "EXT4"}  # the copyreg extension registry: globals by number


def _allowed(module, name):
    return (module, name) in _ALLOWED or (module == "torch" and _STORAGE.match(name) is not None)


def _scan_one(stream, member):
    """Reads one pickle's opcodes from stream; ImportFailure on a global outside the list."""
    memo, last = {}, []  # last: values pushed by the recent pushing opcodes (None: not a string)
    try:
        for op, arg, _ in pickletools.genops(stream):
            name = op.name
            if name in _REFUSED_OPS:
                raise ImportFailure(member + ": pickle opcode " + name + " is not allowed in a state dict")
            if name in ("GLOBAL", "INST"):
                module, _, attr = str(arg).partition(" ")
                if not _allowed(module, attr):
                    raise ImportFailure(member + ": unexpected global " + module + "." + attr +
                                        " (refused: a state dict holds tensors only)")
            if name == "STACK_GLOBAL":
                if len(last) < 2 or not isinstance(last[-1], str) or not isinstance(last[-2], str):
                    raise ImportFailure(member + ": a global whose name is computed (refused)")
                if not _allowed(last[-2], last[-1]):
                    raise ImportFailure(member + ": unexpected global " + last[-2] + "." + last[-1] +
                                        " (refused: a state dict holds tensors only)")
            if name in _MEMO_PUT:
                memo[len(memo) if name == "MEMOIZE" else arg] = last[-1] if last else None
                continue
            if name in _STRING_OPS:
                last.append(arg if isinstance(arg, str) else None)
            elif name in _MEMO_GET:
                last.append(memo.get(arg))
            else:
                last.append(None)
            del last[:-2]
    except ImportFailure:
        raise
    except Exception as e:  # pickletools raises ValueError and others on a damaged stream
        raise ImportFailure(member + ": not a readable pickle stream (" + str(e)[:120] + ")")


def check_torch_file(raw, member):
    """raw: the bytes of a torch.save file (zip or legacy format)."""
    if raw[:4] == b"PK\x03\x04":
        try:
            with zipfile.ZipFile(io.BytesIO(raw)) as z:
                pickles = [n for n in z.namelist() if n.endswith(".pkl")]
                if not pickles:
                    raise ImportFailure(member + ": a torch zip file without data.pkl")
                for n in pickles:
                    _scan_one(io.BytesIO(z.read(n)), member)
        except ImportFailure:
            raise
        except Exception as e:
            raise ImportFailure(member + ": not a readable torch zip file (" + str(e)[:120] + ")")
        return
    # legacy format: magic number, protocol version, sys info, the object, storage keys; then raw data
    stream = io.BytesIO(raw)
    for _ in range(5):
        if stream.tell() >= len(raw):
            break
        _scan_one(stream, member)
