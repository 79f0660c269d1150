# Shared fixtures of the symx Python module's tests (run by ctest: tests/CMakeLists.txt
# sets PYTHONPATH to build/python, SYMX_BIN to build/bin/symx, SYMX_SOURCE_DIR to the repo).
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("SYMX_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SYMX_BIN = os.environ.get("SYMX_BIN", str(SOURCE_DIR / "build" / "bin" / "symx"))
MODEL = SOURCE_DIR / "models" / "exp1" / "a2c_seed004.pt"


def write_config(folder, episodes=12, seed=5, batch=0, extra=""):
    """A small Experiment 1 config: one shipped model, base and reflection."""
    config = pathlib.Path(folder) / "small.yaml"
    config.write_text(
        f"env: {{task: widowx_reach, episodes: {episodes}, seed: {seed}, batch: {batch}}}\n"
        f"models:\n  exp1: [{MODEL}]\n"
        "plugins:\n  - {name: reflect_y, preset: reflection}\n  - {name: rotate_base, preset: rotation}\n"
        "policies:\n  base: {candidates: []}\n  reflection: {candidates: [reflect_y]}\n"
        "  group: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]]}\n"
        "baseline: base\noutput: out\nthreads: 1\nfigures: false\n" + extra)
    return config


def cli(*args):
    """The symx binary: (exit status, stdout, stderr)."""
    done = subprocess.run([SYMX_BIN, *map(str, args)], capture_output=True, text=True, timeout=600)
    return done.returncode, done.stdout, done.stderr


@pytest.fixture
def small_config(tmp_path):
    return write_config(tmp_path)
