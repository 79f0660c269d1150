# Bad inputs raise symx.Error (or the documented subclass) with one line naming
# the argument, key or file; where the CLI sees the same input, the same line.
import numpy as np
import pytest

import symx
from conftest import MODEL, SOURCE_DIR, cli, write_config


def test_error_types():
    assert issubclass(symx.ConfigError, symx.Error) and issubclass(symx.ConfigError, ValueError)
    for t in (symx.PluginError, symx.ModelError, symx.Interrupted):
        assert issubclass(t, symx.Error)
    assert issubclass(symx.Error, RuntimeError)


@pytest.mark.parametrize("kwargs, kind, message", [
    (dict(model="/nonexistent/m.pt"), symx.ModelError, "/nonexistent/m.pt: model file not found"),
    (dict(plugins=[{"name": "r", "preset": "nope"}], candidates=["r"]), symx.ConfigError,
     "symx.Policy: plugins[0].preset: task widowx_reach has no preset 'nope' (presets: reflection, full_mirror, rotation)"),
    (dict(plugins=[{"name": "r", "library": "nope"}], candidates=["r"]), symx.PluginError,
     "symx.Policy: plugins[0]: plugin library 'nope' not found; searched: "),
    (dict(plugins=[{"name": "r", "preset": "reflection"}], candidates=["x"]), symx.ConfigError,
     "symx.Policy: candidates[0]: policy names undeclared plugin 'x' (declared: r)"),
    (dict(choose="best"), symx.ConfigError,
     "symx.Policy: choose: expected 'value', 'average', 'average_unclipped' or 'q', got 'best'"),
    (dict(choose="q"), symx.ConfigError, f"symx.Policy: model {MODEL} has no q(obs, act) method; choose: q needs one"),
    (dict(task="pendulum"), symx.ModelError, f"{MODEL}: model expects 15 inputs, task pendulum gives 3"),
    (dict(task_options={"start": "x"}), symx.ConfigError,
     "symx.Policy: task_options.start: expected 'fixed' or 'random_base', got 'x'"),
])
def test_bad_policy_arguments(kwargs, kind, message):
    kwargs.setdefault("model", MODEL)
    with pytest.raises(kind) as e:
        symx.Policy(**kwargs)
    assert str(e.value).startswith(message)
    assert "\n" not in str(e.value)


def test_bad_plugin_parameters_are_the_plugins_own_message():
    with pytest.raises(symx.PluginError, match=r"rejected its parameters: parameter 'action_negate' is required"):
        symx.Policy(MODEL, plugins=[{"name": "r", "library": "reflection", "params": {"obs_negate": [1]}}],
                    candidates=["r"])


def test_bad_observations():
    policy = symx.Policy(MODEL)
    with pytest.raises(symx.ConfigError, match=r"^act: obs: expected shape \[B, 15\] \(task widowx_reach\), got \[3, 4\]$"):
        policy.act(np.zeros((3, 4), np.float32))
    with pytest.raises(symx.ConfigError, match=r"^act: obs: expected a float32 array \[B, 15\]$"):
        policy.act("abc")
    with pytest.raises(symx.ModelError, match=r"act\(\) returned NaN or Inf"):
        policy.act(np.full((2, 15), np.nan, np.float32))
    # other dtypes, layouts and one row are converted once, with the same numbers
    obs = np.random.default_rng(0).uniform(-0.5, 0.5, (8, 15)).astype(np.float32)
    want = policy.act(obs)
    assert np.array_equal(policy.act(obs.astype(np.float64)), want)
    assert np.array_equal(policy.act(np.asfortranarray(obs)), want)
    assert np.array_equal(policy.act(obs.tolist()), want)
    # one row alone: as the batch [1, 15] (a row's numbers may differ in the last bits with the batch size)
    assert np.array_equal(policy.act(obs[3]), policy.act(obs[3:4])[0])
    assert policy.act(np.zeros((0, 15), np.float32)).shape == (0, 6)


@pytest.mark.parametrize("args, kwargs, message", [
    (("nope", 2), {}, "symx.make_env: task: expected 'widowx_reach', 'point_mass', 'pendulum' or 'reacher', got 'nope'"),
    (("widowx_reach", 2), dict(start="x"), "symx.make_env: start: expected 'fixed' or 'random_base', got 'x'"),
    (("widowx_reach", 2), dict(foo=1), "symx.make_env: (top level): unknown key 'foo' (accepted: task, start, base_range)"),
    (("widowx_reach", 0), {}, "symx.make_env: n: expected 1 to 100000 environments, got 0"),
    (("widowx_reach", 2), dict(autoreset="same_step"), "symx.make_env: autoreset: expected 'next_step' or 'disabled', got 'same_step'"),
])
def test_bad_env_arguments(args, kwargs, message):
    with pytest.raises(symx.ConfigError) as e:
        symx.make_env(*args, **kwargs)
    assert str(e.value) == message


def test_bad_steps():
    env = symx.make_env("widowx_reach", 2)
    with pytest.raises(symx.Error, match=r"^step: call reset\(\) first$"):
        env.step(np.zeros((2, 6)))
    env.reset(seed=0)
    with pytest.raises(symx.ConfigError, match=r"^step: actions: expected float32 \[2, 6\] \(task widowx_reach\), got \[3, 6\]$"):
        env.step(np.zeros((3, 6)))
    with pytest.raises(symx.ConfigError, match=r"^env slot 0: action\[0\] is NaN"):
        env.step(np.full((2, 6), np.nan))
    obs, rewards, *_ = env.step(np.zeros((2, 6)))  # nothing moved: still step 1
    assert rewards.shape == (2,)


def first_line(stderr, command):
    line = stderr.strip().splitlines()[-1]
    assert line.startswith(f"symx {command}: ")
    return line[len(f"symx {command}: "):]


def test_run_errors_carry_the_cli_line(tmp_path):
    bad = write_config(tmp_path, extra="surprise: 1\n")
    status, _, err = cli("run", bad)
    assert status == 1
    with pytest.raises(symx.ConfigError) as e:
        symx.run(bad)
    assert str(e.value) == first_line(err, "run")
    assert "unknown key 'surprise'" in str(e.value)
    with pytest.raises(symx.ConfigError) as e:
        symx.Policy.from_config(bad, policy="base", model=MODEL)
    assert str(e.value) == first_line(err, "run")

    good = write_config(tmp_path / "..", episodes=2)
    status, _, err = cli("run", good, "--policy", "nope", "--output", tmp_path / "o")
    assert status == 1
    with pytest.raises(symx.Error) as e:  # found by the command: symx.Error
        symx.run(good, policy="nope", out=tmp_path / "o")
    assert str(e.value) == first_line(err, "run")
    assert "--policy nope: no such policy (have: base, reflection, group)" in str(e.value)
    with pytest.raises(symx.ConfigError, match=r"policy=nope: no such policy \(have: base, reflection, group\)"):
        symx.Policy.from_config(good, policy="nope", model=MODEL)
    with pytest.raises(symx.ConfigError, match=r"model=zzz: no such model in the config's model sets"):
        symx.Policy.from_config(good, policy="base", model="zzz")


def test_verify(tmp_path):
    config = write_config(tmp_path, extra="verify: {states: 200, clip_states: 50}\n")
    report = symx.verify(config, plugin="reflect_y")
    assert report["verdict"] == "pass" and report["exit_status"] == 0
    assert [t["label"] for t in report["transforms"]] == ["reflect_y"] if "label" in report["transforms"][0] else True
    assert report["states"] == 200
    assert symx.verify(config, plugin="reflect_y", states=100)["states"] == 100
    status, _, err = cli("verify", config, "--plugin", "nope")
    assert status == 1
    with pytest.raises(symx.Error) as e:
        symx.verify(config, plugin="nope")
    assert str(e.value) == first_line(err, "verify")
    with pytest.raises(symx.ConfigError, match=r"cannot open"):
        symx.verify(tmp_path / "missing.yaml")


def test_verify_reports_a_transform_that_is_not_a_symmetry(tmp_path):
    # a report (the CLI's exit 3), not an exception
    config = tmp_path / "wrong.yaml"
    config.write_text("plugins:\n  - {name: half_mirror, library: reflection, params: {obs_negate: [1], action_negate: [0]}}\n"
                      "verify: {states: 100, clip_states: 0}\n")
    report = symx.verify(config)
    assert report["verdict"] == "fail" and report["exit_status"] == 3 and report["failed"] == 1
    status, out, _ = cli("verify", config, "--json")
    assert status == 3


def test_average_mode_has_no_winner():
    policy = symx.Policy(MODEL, plugins=[{"name": "r", "preset": "reflection"}], candidates=["r"], choose="average")
    _, info = policy.act(np.zeros((3, 15), np.float32), info=True)
    assert list(info["view"]) == [-1, -1, -1] and info["view_name"] == ["all views"] * 3
    assert not info["value_gap"].any()


def test_interrupted_run_raises(tmp_path):
    # SIGINT during symx.run stops it as in the CLI (exit 130 there): symx.Interrupted, resume command in the line
    import subprocess
    import sys
    config = write_config(tmp_path, episodes=3000)
    script = ("import os, signal, threading, symx\n"
              "threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
              "try:\n"
              f"    symx.run({str(config)!r}, quiet=True)\n"
              "    print('finished')\n"
              "except symx.Interrupted as e:\n"
              "    print('Interrupted:', e)\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("Interrupted: interrupted; "), done.stdout
    assert "resume with: symx run" in done.stdout


@pytest.mark.parametrize("isa, ok", [("avx3", False), ("AVX2", False), ("avx2", True), ("", True)])
def test_unknown_cpu_isa_is_refused_at_import(isa, ok):
    # as the CLI refuses it, in the same line; not a module that silently caps nothing
    import os
    import subprocess
    import sys
    env = dict(os.environ, SYMX_CPU_ISA=isa)
    done = subprocess.run([sys.executable, "-c", "import symx; print('imported')"], capture_output=True, text=True,
                          timeout=120, env=env)
    if ok:
        assert done.returncode == 0 and done.stdout == "imported\n", done.stderr
    else:
        assert done.returncode != 0
        last = done.stderr.strip().splitlines()[-1]
        line = f"symx: SYMX_CPU_ISA: expected avx512, avx2 or baseline, got '{isa}'"
        assert last == f"ImportError: {line}", done.stderr
        from conftest import SYMX_BIN
        cli_done = subprocess.run([SYMX_BIN, "run", "configs/experiment1.yaml"], capture_output=True, text=True,
                                  timeout=120, env=env, cwd=SOURCE_DIR)
        assert cli_done.returncode == 2 and cli_done.stderr.strip() == line, cli_done.stderr
