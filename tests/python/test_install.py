# The module installed under a prefix (cmake --install) imports from
# <prefix>/lib/python3/dist-packages and finds the plugins, the plugin probe
# and the isolation server of that prefix, not of the build tree.
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from conftest import MODEL

BUILD = os.environ.get("SYMX_BUILD_DIR")


@pytest.mark.skipif(not BUILD or shutil.which("cmake") is None, reason="needs SYMX_BUILD_DIR and cmake")
def test_installed_module(tmp_path):
    prefix = tmp_path / "prefix"
    done = subprocess.run(["cmake", "--install", BUILD, "--prefix", str(prefix)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    site = prefix / "lib" / "python3" / "dist-packages"
    assert list(site.glob("symx*.so"))
    script = (
        "import numpy as np, symx\n"
        f"p = symx.Policy({str(MODEL)!r}, plugins=[{{'name': 'r', 'preset': 'reflection', 'isolate': True}}],"
        " candidates=['r'])\n"
        "print(symx.__file__)\n"
        "print(*p.plugin_files)\n"
        "print(p.act(np.zeros((2, 15), np.float32)).shape)\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "SYMX_PLUGIN_PATH")}
    env["PYTHONPATH"] = str(site)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    module, plugin, shape = done.stdout.splitlines()
    assert pathlib.Path(module).resolve().parent == site.resolve()
    assert pathlib.Path(plugin).resolve() == (prefix / "lib" / "symx" / "plugins" / "libsymx_reflection.so").resolve()
    assert shape == "(2, 6)"
    # the prefix's TorchScript engine (lib/symx/libsymx_torchscript.so) for a model that is no trainer
    # export, and its trainer (libexec/symx/symx_trainer) behind `symx train`
    sb3 = pathlib.Path(MODEL).resolve().parents[1] / "pendulum" / "rl_zoo_a2c.pt"
    engine = subprocess.run([sys.executable, "-c", f"import symx; p = symx.Policy({str(sb3)!r}, task='pendulum');"
                             " print(p.engine)"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert engine.returncode == 0 and engine.stdout == "torchscript\n", engine.stderr
    schema = subprocess.run([str(prefix / "bin" / "symx"), "train", "--schema"], capture_output=True, text=True)
    assert schema.returncode == 0 and "learning_rate" in schema.stdout, schema.stderr
    # without the prefix's probe the host refuses to load plugins, naming it
    os.remove(prefix / "libexec" / "symx" / "symx_plugin_probe")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode != 0
    assert "symx.PluginError" in done.stderr
    assert f"the plugin probe {prefix.resolve()}/libexec/symx/symx_plugin_probe is missing" in done.stderr, done.stderr
