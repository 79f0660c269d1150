# The examples of examples/python run and print what they promise.
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def run_example(name, *args):
    env = dict(os.environ)
    done = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "python" / name), *args],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_evaluate_reflection():
    out = run_example("evaluate_reflection.py")
    assert re.match(r"reflection: success \d+%, mean return -?\d+\.\d{3}, steps won: \{'identity': ", out), out


def test_own_model(tmp_path):
    out = run_example("own_model.py", str(tmp_path / "mine.pt"))
    assert (tmp_path / "mine.pt").is_file()
    lines = out.splitlines()
    assert lines[0].startswith("base: mean return ") and lines[1].startswith("reflection: mean return "), out
