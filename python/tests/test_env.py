"""The Python view of every C++ environment: identical to the C++ environment (as the CLI prints
it), Gymnasium's reset/step contract, spaces, seeding, terminated vs truncated, bad input."""

import json
import os
import subprocess

import numpy as np
import pytest

import neuromod

ENVS = neuromod.environment_names()
ENVS = [e for e in ENVS if e != "python"]


def configs(name):
    """The default config and the first shipped config of an environment (the C++ conformance
    suite covers every shipped config; this checks the Python path on each kind of config)."""
    shipped = neuromod.environment_info(name)["shipped_configs"][:1]
    return [None] + [f"{name}/{c}" for c in shipped if name != "nav2d"]


def action_sequence(env, count, seed):
    space = env.action_space
    space.seed(seed)
    return [space.sample() for _ in range(count)]


def cli_steps(cli, name, config, actions, continuous):
    cmd = [cli, "env", name, "--jsonl", "--with-obs", "--seed", "0"]
    if config is not None:
        cmd += ["--config", os.path.join(neuromod._neuromod.config_root(), "envs", config)]
    text = json.dumps([[float(x) for x in a] for a in actions] if continuous
                      else [int(a) for a in actions])
    out = subprocess.run(cmd + ["--actions", text], check=True, capture_output=True, text=True)
    return [json.loads(line) for line in out.stdout.splitlines()]


@pytest.mark.parametrize("name", ENVS)
def test_python_view_matches_cpp(cli, name):
    for config in configs(name):
        env = neuromod.make(name, config=config)
        continuous = not hasattr(env.action_space, "n")
        actions = action_sequence(env, 60, seed=7)
        expected = cli_steps(cli, name, config, actions, continuous)
        env.reset(seed=0)
        episode_over = False
        for a, rec in zip(actions, expected, strict=True):
            if episode_over:
                env.reset()  # the CLI's auto-reset continues the environment's random stream
            obs, reward, terminated, truncated, info = env.step(a)
            assert reward == rec["reward"], (name, config, rec)
            assert terminated == rec["terminated"] and truncated == rec["truncated"], rec
            assert info.get("state", "") == rec["state"]
            want = np.asarray(rec["obs"], dtype=obs.dtype)
            assert obs.tobytes() == want.tobytes(), (name, config, rec["t"])
            episode_over = terminated or truncated


@pytest.mark.parametrize("name", ENVS)
def test_gymnasium_contract(name):
    env = neuromod.make(name)
    obs, info = env.reset(seed=3)
    assert isinstance(obs, np.ndarray) and isinstance(info, dict)
    assert obs.dtype == env.observation_space.dtype
    assert obs.shape == env.observation_space.shape
    assert env.observation_space.contains(obs)
    assert env.unwrapped is env and env.spec.id == f"neuromod/{name}-v0"
    trajectory = []
    for a in action_sequence(env, 200, seed=1):
        assert env.action_space.contains(a)
        out = env.step(a)
        assert len(out) == 5
        obs, reward, terminated, truncated, info = out
        assert isinstance(reward, float) and isinstance(terminated, bool)
        assert isinstance(truncated, bool) and isinstance(info, dict)
        assert env.observation_space.contains(obs), (name, obs)
        trajectory.append((obs.tobytes(), reward, terminated, truncated))
        if terminated or truncated:
            with pytest.raises(neuromod.ResetNeeded):
                env.step(a)
            env.reset()
    # Seeding: the same seed and actions give the same trajectory.
    env.reset(seed=3)
    again = []
    for a in action_sequence(env, 200, seed=1):
        obs, reward, terminated, truncated, _ = env.step(a)
        again.append((obs.tobytes(), reward, terminated, truncated))
        if terminated or truncated:
            env.reset()
    assert again == trajectory
    picture = env.render()
    assert picture.dtype == np.uint8 and picture.ndim == 3 and picture.shape[2] == 3
    env.close()


def test_uint8_images_stay_uint8():
    env = neuromod.make("ctgraph", observation="image")
    obs, _ = env.reset(seed=0)
    assert obs.dtype == np.uint8 and obs.shape == (12, 12)
    assert neuromod.make("minigrid").reset()[0].dtype == np.uint8
    assert neuromod.make("nav2d").reset()[0].dtype == np.float32


def test_terminated_vs_truncated():
    # CT-graph with a 3-step time limit: the first 3 steps of the optimal path truncate.
    env = neuromod.make("ctgraph", depth=3, overrides={"max_episode_steps": 3})
    env.reset(seed=0)
    flags = [env.step(a)[2:4] for a in env.describe()["optimal_actions"][:3]]
    assert flags == [(False, False), (False, False), (False, True)]
    # The optimal path ends the episode by termination (reward 1 on the way).
    env = neuromod.make("ctgraph", depth=2, goal=2)
    env.reset(seed=0)
    total = 0.0
    for a in env.describe()["optimal_actions"]:
        _, r, terminated, truncated, _ = env.step(a)
        total += r
    assert terminated and not truncated and total == 1.0
    # Minigrid's time limit is a truncation.
    grid = neuromod.make("minigrid", max_steps=5)
    grid.reset(seed=0)
    results = [grid.step(0)[2:4] for _ in range(5)]  # turning left never reaches the goal
    assert results[-1] == (False, True) and all(r == (False, False) for r in results[:-1])


def test_make_options_and_errors():
    env = neuromod.make("ctgraph", depth=3, branching=2, goal=5)
    assert env.config["graph_shape"]["depth"] == 3 and env.config["goal"] == 5
    env = neuromod.make("ctgraph", overrides={"graph_shape.depth": 3})
    assert env.describe()["depth"] == 3
    with pytest.raises(ValueError, match="unknown option 'dept'.*depth"):
        neuromod.make("ctgraph", dept=3)
    with pytest.raises(ValueError, match="unknown config key 'graph_shape.deep'.*graph_shape.depth"):
        neuromod.make("ctgraph", overrides={"graph_shape.deep": 3})
    with pytest.raises(ValueError, match="graph_shape.depth"):
        neuromod.make("ctgraph", depth="three")
    with pytest.raises(ValueError, match="unknown environment 'nope'.*ctgraph"):
        neuromod.make("nope")
    with pytest.raises(ValueError, match="does not exist"):
        neuromod.make("ctgraph", config="no_such_file.yaml")


def test_bad_actions_raise_clear_errors():
    env = neuromod.make("ctgraph", depth=2)
    with pytest.raises(neuromod.ResetNeeded, match="not been reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(TypeError, match="integer"):
        env.step(1.0)
    with pytest.raises(TypeError, match="integer"):
        env.step("1")
    with pytest.raises(ValueError, match="out of range.*0..2"):
        env.step(3)
    with pytest.raises(ValueError, match="out of range"):
        env.step(-1)
    env.step(np.int64(1))  # numpy integers are fine
    nav = neuromod.make("nav2d")
    nav.reset(seed=0)
    with pytest.raises(ValueError, match="2 numbers"):
        nav.step([0.1])
    with pytest.raises(ValueError, match="2 numbers"):
        nav.step("ab")
    with pytest.raises(ValueError, match="not finite"):
        nav.step([np.nan, 0.0])
    with pytest.raises(ValueError, match="options are not supported"):
        env.reset(options={"x": 1})
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)


def test_vector_env_matches_single_envs_and_auto_resets():
    n, seed = 5, 11
    venv = neuromod.VectorEnv("ctgraph", n, depth=2, autoreset_mode="same_step")
    singles = [neuromod.make("ctgraph", depth=2) for _ in range(n)]
    obs, _ = venv.reset(seed=seed)
    assert obs.shape == (n, 12, 12) and obs.dtype == np.uint8
    assert venv.observation_space.shape == (n, 12, 12)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=seed + i)  # Gymnasium's rule: copy i gets seed + i
        assert o.tobytes() == obs[i].tobytes()
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(60):
        actions = rng.integers(0, 3, size=n)
        obs, rewards, terminated, truncated, infos = venv.step(actions)
        assert rewards.dtype == np.float64 and terminated.dtype == np.bool_
        assert rewards.shape == terminated.shape == truncated.shape == (n,)
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(int(actions[i]))
            assert (r, te, tr) == (rewards[i], terminated[i], truncated[i])
            if te or tr:
                ended += 1
                assert infos["_final_obs"][i]
                assert infos["final_obs"][i].tobytes() == o.tobytes()
                o, _ = e.reset()  # same-step auto-reset continues the copy's stream
            assert o.tobytes() == obs[i].tobytes()
    assert ended > 0


def test_vector_env_views_and_bad_batches():
    venv = neuromod.VectorEnv("ctgraph", 3, depth=1, copy=False)
    obs, _ = venv.reset(seed=0)
    assert not obs.flags.writeable
    with pytest.raises(TypeError, match="integer array"):
        venv.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        venv.step(np.zeros(4, dtype=np.int64))
    with pytest.raises(ValueError, match="out of range"):
        venv.step(np.array([0, 1, 9]))
    # Any integer dtype and layout is read (converted once when not contiguous int64).
    for actions in (np.array([1, 1, 1], np.int32), np.array([1, 0, 1, 0, 1])[::2],
                    np.array([1, 1, 1], dtype=">i8"), [1, 1, 1]):
        venv.reset(seed=0)
        reference = neuromod.VectorEnv("ctgraph", 3, depth=1)
        reference.reset(seed=0)
        got = venv.step(actions)[0].copy()
        want = reference.step(np.asarray(actions, dtype=np.int64))[0]
        assert np.array_equal(got, want)
    before = obs.copy()
    venv.step(np.array([1, 1, 1]))
    assert venv.num_envs == 3 and before.shape == obs.shape
    cont = neuromod.VectorEnv("nav2d", 4)
    o, _ = cont.reset(seed=2)
    assert o.shape == (4, 2) and o.dtype == np.float32
    o, r, te, tr, _ = cont.step(np.full((4, 2), 0.05, dtype=np.float32))
    assert o.shape == (4, 2) and r.shape == (4,)
    with pytest.raises(ValueError, match="4 rows of 2"):
        cont.step(np.zeros((4, 3)))
    with pytest.raises(neuromod.ResetNeeded):
        neuromod.VectorEnv("nav2d", 2).step(np.zeros((2, 2)))
