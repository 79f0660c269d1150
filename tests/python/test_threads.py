# Several Python threads calling one symx.Policy: each call gets its own plugin
# instances and scratch buffers, the model is shared as in symx run; the GIL is
# released, so the results are those of the same calls made one after another.
import threading

import numpy as np

import symx
from conftest import MODEL


def test_threads_share_one_policy():
    policy = symx.Policy(MODEL, plugins=[{"name": "reflect_y", "preset": "reflection"},
                                         {"name": "rotate_base", "preset": "rotation"}],
                         candidates=["reflect_y", "rotate_base", ["rotate_base", "reflect_y"]])
    env = symx.make_env("widowx_reach", 64, start="random_base")
    batches = []
    obs, _ = env.reset(seed=3)
    for _ in range(16):
        batches.append(obs)
        obs, *_ = env.step(policy.act(obs))
    want = [policy.act(b, info=True) for b in batches]
    errors, results = [], {}

    def worker(k):
        try:
            for rep in range(5):
                for j in range(len(batches)):
                    j = (j + k) % len(batches)  # the threads work on different batches at once
                    results[(k, rep, j)] = policy.act(batches[j], info=True)
        except Exception as e:  # noqa: BLE001 (reported below)
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(results) == 4 * 5 * len(batches)
    for (k, rep, j), (actions, info) in results.items():
        assert np.array_equal(actions, want[j][0])
        assert np.array_equal(info["view"], want[j][1]["view"])
        assert np.array_equal(info["value_gap"], want[j][1]["value_gap"])


def test_threads_overlap():
    # the GIL is released while a call computes: two threads' calls run at once
    policy = symx.Policy(MODEL)
    obs = np.zeros((20000, 15), np.float32)
    import time
    start = time.perf_counter()
    policy.act(obs)
    one = time.perf_counter() - start
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    policy.act(obs)
    policy.act(obs)
    stop.set()
    t.join()
    # the ticker kept running while act computed (held GIL: about 2 ticks)
    assert len(ticks) >= 6, (len(ticks), one)


def test_one_env_refuses_a_second_thread():
    # a TaskBatch is not thread-safe: a call while another thread's call runs is refused, not raced
    env = symx.make_env("widowx_reach", 20000, autoreset="disabled")
    env.reset(seed=0)
    actions = np.zeros((20000, 6), np.float32)
    refused, other = [], []

    def worker():
        for _ in range(30):
            try:
                env.step(actions)
            except symx.Error as e:
                (refused if "not thread-safe" in str(e) else other).append(str(e))

    threads = [threading.Thread(target=worker) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not other
    assert refused and refused[0] == "symx.Env is not thread-safe: use one env per thread"


def test_runs_from_two_threads_take_turns_and_leave_stderr_working(tmp_path):
    """symx.run redirects fds 1 and 2 and installs signal handlers while it
    runs: calls from two threads take turns, each returns its own summary,
    and the process's stderr is its own again afterwards."""
    from conftest import write_config
    config = write_config(tmp_path, episodes=4)
    results, errors = {}, []

    def run(name):
        try:
            results[name] = symx.run(config, out=tmp_path / name, quiet=True)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=run, args=(n,)) for n in ("a", "b", "c")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    strip = [{k: v for k, v in results[n].items() if k != "provenance"} for n in ("a", "b", "c")]
    assert strip[0] == strip[1] == strip[2]
    import os
    assert not os.readlink("/proc/self/fd/2").startswith("/memfd:"), os.readlink("/proc/self/fd/2")


def test_run_in_a_process_that_looks_launched_by_mpirun_stays_single(tmp_path, monkeypatch):
    """The Python module never starts MPI: under mpirun (or mpi4py) the
    process's MPI is the caller's. Two runs in one such process both work."""
    from conftest import write_config
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "2")
    monkeypatch.setenv("OMPI_COMM_WORLD_RANK", "0")
    config = write_config(tmp_path, episodes=2)
    first = symx.run(config, out=tmp_path / "one", quiet=True)
    second = symx.run(config, out=tmp_path / "two", quiet=True)
    assert first["groups"] == second["groups"]
