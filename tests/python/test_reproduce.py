# A plain Python loop over symx.make_env and symx.Policy reproduces symx run's
# episodes exactly: the job files' 17-digit numbers as floats, episodes.csv as text.
import csv
import json

import numpy as np
import pytest

import symx
from conftest import MODEL, cli, write_config

POLICIES = ["base", "reflection", "group"]


def job_rows(out, policy):
    path = out / "jobs" / f"exp1__{MODEL.stem}__{policy}.csv"
    lines = path.read_text().splitlines()[1:]  # after the fingerprint line
    return list(csv.DictReader(lines))


def play(policy, env, seed, first, n_steps):
    """The episodes of one batch, as a user would write the loop; returns one dict per slot."""
    obs, _ = env.reset(seed=seed, episode=first)
    n = env.num_envs
    ret = np.zeros(n)
    wins = np.zeros((n, len(policy.candidates)), dtype=int)
    gap = np.zeros(n)
    live = np.ones(n, dtype=bool)
    ended = {}
    for _ in range(n_steps):
        actions, info = policy.act(obs, info=True)
        obs, rewards, terminated, truncated, infos = env.step(actions)
        ret[live] += rewards[live]
        np.add.at(wins, (np.flatnonzero(live), info["view"][live]), 1)
        gap[live] += info["value_gap"][live].astype(np.float64)
        for i in np.flatnonzero(infos.get("_episode_return", np.zeros(n, bool))):
            ended[i] = dict(episode=int(infos["episode_index"][i]), ret=ret[i], own_ret=infos["episode_return"][i],
                            min_distance=infos["min_distance"][i], final_distance=infos["final_distance"][i],
                            success=bool(infos["success"][i]), wins=wins[i].copy(), steps=int(infos["step"][i]),
                            gap=gap[i])
        live &= ~(terminated | truncated)
        if not live.any():
            break
    return [ended[i] for i in range(n)]


def check(rows, episodes, labels):
    assert len(rows) == len(episodes)
    for row, e in zip(rows, episodes):
        assert int(row["episode"]) == e["episode"]
        assert float(row["return"]) == e["ret"] == e["own_ret"]
        assert float(row["min_distance"]) == e["min_distance"]
        assert float(row["final_distance"]) == e["final_distance"]
        assert row["success"] == ("1" if e["success"] else "0")
        assert row["wins"] == "|".join(f"{l}:{w}" for l, w in zip(labels, e["wins"]))
        assert float(row["mean_value_gap"]) == e["gap"] / e["steps"]


def test_loop_reproduces_symx_run(tmp_path):
    config = write_config(tmp_path, episodes=12, seed=5)
    status, _, err = cli("run", config)
    assert status == 0, err
    out = tmp_path / "out"
    csv_rows = list(csv.DictReader((out / "episodes.csv").read_text().splitlines()))
    for name in POLICIES:
        policy = symx.Policy.from_config(config, policy=name, model="exp1/" + MODEL.stem)
        # the native engine inside Python too (LibTorch's BLAS and Sleef are not global there)
        assert policy.engine == "native" and policy.engine_reason == ""
        # as symx run's episode loop: a finished slot stays as it ended
        env = symx.make_env("widowx_reach", 12, autoreset="disabled")
        episodes = play(policy, env, seed=5, first=0, n_steps=env.episode_steps)
        check(job_rows(out, name), episodes, policy.candidates)
        # episodes.csv shows 9 significant digits
        mine = [r for r in csv_rows if r["policy"] == name]
        for row, e in zip(mine, episodes):
            assert row["return"] == "%.9g" % e["ret"]
            assert row["min_distance"] == "%.9g" % e["min_distance"]


def test_next_step_autoreset_reproduces_batched_run(tmp_path):
    # env.batch 4: symx run steps episodes 0-3, 4-7, 8-11; a 4-slot env with
    # Gymnasium's next-step autoreset starts 4-7 on the step after 0-3 end
    config = write_config(tmp_path, episodes=12, seed=9, batch=4)
    status, _, err = cli("run", config, "--policy", "reflection")
    assert status == 0, err
    policy = symx.Policy.from_config(config, policy="reflection", model=MODEL)
    env = symx.make_env("widowx_reach", 4)
    obs, infos = env.reset(seed=9)
    assert list(infos["episode_index"]) == [0, 1, 2, 3]
    ret = np.zeros(4)
    got = {}
    for _ in range(3 * (env.episode_steps + 1) - 1):
        actions = policy.act(obs)
        obs, rewards, terminated, truncated, infos = env.step(actions)
        ret += rewards
        if "_episode_return" in infos:
            assert truncated.all() and not terminated.any()  # widowx episodes end by the time limit
            for i in range(4):
                got[int(infos["episode_index"][i])] = ret[i]
            ret[:] = 0
        elif (infos["step"] == 0).all():  # the autoreset step: no reward, the next episodes
            assert not rewards.any() and not truncated.any()
    assert sorted(got) == list(range(12))
    rows = job_rows(tmp_path / "out", "reflection")
    assert [float(r["return"]) for r in rows] == [got[k] for k in range(12)]


def test_run_returns_the_summary(tmp_path):
    config = write_config(tmp_path, episodes=6, seed=2)
    summary = symx.run(config, out=tmp_path / "py", quiet=True)
    status, _, err = cli("run", config, "--output", tmp_path / "cli")
    assert status == 0, err
    on_disk = json.loads((tmp_path / "cli" / "summary.json").read_text())
    summary.pop("provenance")
    on_disk.pop("provenance")
    assert summary == on_disk


def test_run_overrides(tmp_path):
    config = write_config(tmp_path, episodes=12, seed=2)
    summary = symx.run(config, episodes=3, seed=7, policy="reflection", out=tmp_path / "o", quiet=True)
    assert summary["episodes_per_model"] == 3
    rows = list(csv.DictReader((tmp_path / "o" / "episodes.csv").read_text().splitlines()))
    assert [(r["policy"], r["episode"], r["seed"]) for r in rows] == [("reflection", str(k), "7") for k in range(3)]


def test_run_numerics_fast_is_eigens_tanh_and_says_so(tmp_path):
    config = write_config(tmp_path, episodes=3, seed=2)
    fast = symx.run(config, numerics="fast", out=tmp_path / "f", quiet=True)
    exact = symx.run(config, out=tmp_path / "e", quiet=True)
    assert fast["provenance"]["model_numerics"]["exact"] == 0 and fast["provenance"]["model_numerics"]["fast"] > 0
    assert exact["provenance"]["model_numerics"]["fast"] == 0
    returns = lambda d: [r["return"] for r in csv.DictReader((tmp_path / d / "episodes.csv").read_text().splitlines())]
    assert returns("f") != returns("e")  # other last digits
    with pytest.raises(symx.ConfigError, match="--numerics: expected exact or fast, got 'quick'"):
        symx.run(config, numerics="quick", out=tmp_path / "q", quiet=True)


def test_policy_numerics_from_the_config_or_the_argument(tmp_path):
    fast_config = write_config(tmp_path, extra="numerics: fast\n")
    fast = symx.Policy.from_config(fast_config, policy="reflection")
    exact = symx.Policy(MODEL, plugins=[{"name": "reflect_y", "preset": "reflection"}], candidates=["reflect_y"])
    assert (fast.numerics, exact.numerics) == ("fast", "exact")
    also_fast = symx.Policy(MODEL, plugins=[{"name": "reflect_y", "preset": "reflection"}], candidates=["reflect_y"],
                            numerics="fast")
    env = symx.make_env("widowx_reach", n=16)
    obs, _ = env.reset(seed=3)
    a, b, c = exact.act(obs), fast.act(obs), also_fast.act(obs)
    assert np.array_equal(b, c) and not np.array_equal(a, b)
    assert np.abs(a - b).max() < 1e-4
    with pytest.raises(symx.ConfigError, match="numerics: expected exact or fast, got 'quick'"):
        symx.Policy(MODEL, numerics="quick")


def test_the_engine_says_why_it_is_torchscript(tmp_path, monkeypatch):
    config = write_config(tmp_path, episodes=2, seed=1)
    monkeypatch.setenv("SYMX_MODEL_ENGINE", "torchscript")
    forced = symx.Policy.from_config(config, policy="reflection", model="exp1/" + MODEL.stem)
    assert (forced.engine, forced.engine_reason) == ("torchscript", "SYMX_MODEL_ENGINE=torchscript")
    monkeypatch.delenv("SYMX_MODEL_ENGINE")
    native = symx.Policy.from_config(config, policy="reflection", model="exp1/" + MODEL.stem)
    assert (native.engine, native.engine_reason) == ("native", "")
