# symx.make_env's Gymnasium conventions: next-step autoreset with episodes of
# different lengths (point_mass with terminate), episode indices, infos and masks.
import numpy as np
import pytest

import symx


def controller(obs):
    # point_mass: obs[2:4] is goal - position; head there at full speed
    return np.clip(4.0 * obs[:, 2:4], -1.0, 1.0).astype(np.float32)


def play_alone(episode, seed):
    """Episode `episode` of `seed` in a one-slot env: its return and length."""
    env = symx.make_env("point_mass", 1, autoreset="disabled", terminate=True, start="random")
    obs, _ = env.reset(seed=seed, episode=episode)
    total = 0.0
    for t in range(env.episode_steps):
        obs, rewards, terminated, truncated, infos = env.step(controller(obs))
        total += rewards[0]
        if terminated[0] or truncated[0]:
            return total, t + 1, bool(terminated[0])
    raise AssertionError("the episode did not end")


def test_next_step_autoreset_with_episodes_of_different_lengths():
    env = symx.make_env("point_mass", 4, terminate=True, start="random")
    assert env.autoreset_mode == "next_step"
    obs, infos = env.reset(seed=11)
    assert list(infos["episode_index"]) == [0, 1, 2, 3] and env.seed == 11
    returns = np.zeros(4)
    finished = {}
    pending = np.zeros(4, dtype=bool)
    lengths = set()
    started = set(infos["episode_index"].tolist())
    for _ in range(200):
        obs, rewards, terminated, truncated, infos = env.step(controller(obs))
        started |= set(infos["episode_index"].tolist())
        # a slot reset by this step: reward 0, not over, step 0, a new episode index
        assert not rewards[pending].any() and not (terminated | truncated)[pending].any()
        assert (infos["step"][pending] == 0).all()
        returns[~pending] += rewards[~pending]
        over = terminated | truncated
        if over.any():
            assert np.array_equal(infos["_episode_return"], over)
            for i in np.flatnonzero(over):
                k = int(infos["episode_index"][i])
                assert infos["episode_return"][i] == returns[i]
                finished[k] = (returns[i], int(infos["step"][i]), bool(terminated[i]))
                lengths.add(int(infos["step"][i]))
                returns[i] = 0.0
        else:
            assert "_episode_return" not in infos
        pending = over
    assert len(lengths) > 1, "the episodes should end at different steps"
    assert started == set(range(len(started)))  # each reset takes the next unused index
    assert len(finished) > 12
    for k, got in list(finished.items())[:12]:
        assert got == play_alone(k, 11)


def test_reset_episode_and_seed():
    env = symx.make_env("widowx_reach", 3, start="random_base")
    a, _ = env.reset(seed=4, episode=10)
    b, _ = symx.make_env("widowx_reach", 1, start="random_base").reset(seed=4, episode=12)
    assert np.array_equal(a[2], b[0])
    _, infos = env.reset()  # the next episodes of the same seed
    assert list(infos["episode_index"]) == [13, 14, 15]
    _, infos = env.reset(seed=5)  # a new seed counts from 0
    assert list(infos["episode_index"]) == [0, 1, 2] and env.seed == 5
    with pytest.raises(symx.ConfigError, match="reset: episode: expected an index >= 0, got -1"):
        env.reset(episode=-1)
    c, _ = env.reset(seed=4, options={"episode": 10})  # Gymnasium's spelling
    assert np.array_equal(a, c)
    with pytest.raises(symx.ConfigError, match=r"reset: options: unknown key 'mask' \(accepted: episode\)"):
        env.reset(options={"mask": 1})


def test_disabled_autoreset_keeps_finished_slots():
    env = symx.make_env("widowx_reach", 2, autoreset="disabled")
    obs, _ = env.reset(seed=0)
    for _ in range(env.episode_steps):
        obs, rewards, terminated, truncated, infos = env.step(np.zeros((2, 6), np.float32))
    assert truncated.all() and "_success" in infos
    again, rewards, terminated, truncated, infos = env.step(np.ones((2, 6), np.float32))
    assert np.array_equal(again, obs) and not rewards.any() and truncated.all()
    assert "_success" not in infos  # reported once, when it ended


def test_spec_and_options():
    env = symx.make_env("widowx_reach", 2, start="random_base")
    assert env.obs_dim == 15 and env.act_dim == 6 and env.num_envs == 2
    assert env.options["start"] == "random_base"
    assert env.spec["metrics"] == ["min_distance", "final_distance"]
    assert np.array_equal(env.action_low, -env.action_high)
    assert "widowx_reach" in symx.tasks() and "start" in symx.tasks()["widowx_reach"]["options"]


def test_nan_action_moves_no_slot_when_some_have_ended():
    env = symx.make_env("point_mass", 8, terminate=True, start="random")
    obs, _ = env.reset(seed=11)
    for _ in range(200):  # until a step where some slots end and at least two play on
        obs, rewards, terminated, truncated, infos = env.step(controller(obs))
        over = terminated | truncated
        if over.any() and (~over).sum() >= 2:
            break
    else:
        pytest.skip("no step with some slots ended and two live")
    before = infos["step"].copy()
    live = np.flatnonzero(~over)
    bad = controller(obs)
    bad[live[-1], 1] = np.nan
    with pytest.raises(symx.ConfigError, match=rf"^env slot {live[-1]}: action\[1\] is NaN"):
        env.step(bad)
    _, _, _, _, infos = env.step(controller(obs))
    # the refused step moved no slot and reset none: this one resets the ended, steps the live
    assert (infos["step"][live] == before[live] + 1).all()
    assert (infos["step"][over] == 0).all()
