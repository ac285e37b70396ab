"""Gymnasium-facing properties checked on the module itself (with or without gymnasium):
inspectable reset/step signatures, np_random following the seed, unseeded resets continuing the
stream, OS-entropy seeds for fresh environments unless a default seed is asked for, seed lists and
reset masks for VectorEnv, both autoreset modes' sequences, actions from numpy scalars and torch
tensors, and pickling of Env and VectorEnv through their C++ state."""

import copy
import inspect
import pickle

import numpy as np
import pytest

import neuromod

P = inspect.Parameter


def test_reset_and_step_signatures_are_inspectable():
    env = neuromod.make("ctgraph")
    reset = inspect.signature(env.reset).parameters
    assert list(reset) == ["seed", "options"]
    assert all(p.kind is P.KEYWORD_ONLY and p.default is None for p in reset.values())
    step = inspect.signature(env.step).parameters
    assert list(step) == ["action"] and step["action"].kind is P.POSITIONAL_ONLY
    venv = neuromod.VectorEnv("ctgraph", 2)
    assert list(inspect.signature(venv.reset).parameters) == ["seed", "options"]
    assert list(inspect.signature(venv.step).parameters) == ["actions"]
    # The fast C entry points are what is called (no Python wrapper in between).
    assert type(env.step).__name__ == "builtin_function_or_method"
    assert type(env.reset).__name__ == "builtin_function_or_method"


def test_np_random_follows_the_seed():
    env = neuromod.make("ctgraph")
    assert env._np_random is None  # before any reset, as Gymnasium's Env
    env.reset(seed=123)
    first = copy.deepcopy(env.np_random)
    assert first.bit_generator.state == np.random.default_rng(123).bit_generator.state
    assert env.np_random_seed == 123
    env.np_random.random()  # drawn from, then reseeded: back to the seed's state
    env.reset()
    assert env.np_random_seed == 123  # an unseeded reset keeps the generator
    env.reset(seed=123)
    assert env.np_random.bit_generator.state == first.bit_generator.state
    env.reset(seed=456)
    assert env.np_random.bit_generator.state != first.bit_generator.state
    mine = np.random.default_rng(9)
    env.np_random = mine
    assert env.np_random is mine and env.np_random_seed == -1


def trajectory(env, actions, seed=None):
    env.reset() if seed is None else env.reset(seed=seed)
    out = []
    for a in actions:
        obs, r, te, tr, info = env.step(a)
        out.append((obs.tobytes(), r, te, tr, info.get("state")))
        if te or tr:
            env.reset()
    return out


def test_fresh_environments_draw_os_seeds_unless_a_default_seed_is_given():
    seeds = set()
    for _ in range(4):
        env = neuromod.make("ctgraph")
        env.reset()
        seeds.add(env.np_random_seed)
    assert len(seeds) == 4  # 64-bit seeds from the OS: distinct
    actions = [int(a) for a in np.random.default_rng(0).integers(0, 3, 80)]
    fixed = trajectory(neuromod.make("ctgraph", default_seed=11), actions)
    assert fixed == trajectory(neuromod.make("ctgraph"), actions, seed=11)
    assert neuromod.make("ctgraph", default_seed=11).reset()[0].shape == (12, 12)
    venv = neuromod.VectorEnv("ctgraph", 3, default_seed=4)
    reference = neuromod.VectorEnv("ctgraph", 3)
    a, b = venv.reset(), reference.reset(seed=4)
    assert np.array_equal(a[0], b[0])


def test_unseeded_resets_continue_the_stream():
    actions = [int(a) for a in np.random.default_rng(1).integers(0, 3, 40)]
    env = neuromod.make("minigrid")
    env.reset(seed=3)
    trajectory(env, actions[:10], seed=3)
    second = trajectory(env, actions)  # reset() continues
    env.reset(seed=3)
    trajectory(env, actions[:10], seed=3)
    assert trajectory(env, actions) == second
    # An unseeded reset is not a replay of the seeded one.
    venv = neuromod.VectorEnv("minigrid", 4)
    first, _ = venv.reset(seed=0)
    again, _ = venv.reset()
    replay, _ = neuromod.VectorEnv("minigrid", 4).reset(seed=0)
    assert np.array_equal(first, replay) and not np.array_equal(first, again)


def test_vector_seeds_are_gymnasiums_seed_plus_index_or_a_list():
    n = 3
    venv = neuromod.VectorEnv("minigrid", n)
    obs, _ = venv.reset(seed=10)
    for i in range(n):
        single, _ = neuromod.make("minigrid").reset(seed=10 + i)
        assert np.array_equal(obs[i], single)
    obs, _ = venv.reset(seed=[5, None, 7])
    assert np.array_equal(obs[0], neuromod.make("minigrid").reset(seed=5)[0])
    assert np.array_equal(obs[2], neuromod.make("minigrid").reset(seed=7)[0])
    with pytest.raises(ValueError, match="2 seeds given for 3 copies"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, -2, 3])
    # reset_mask resets only the chosen copies.
    before, _ = venv.reset(seed=0)
    after, infos = venv.reset(seed=[None, 99, None],
                              options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(before[0], after[0]) and np.array_equal(before[2], after[2])
    assert np.array_equal(after[1], neuromod.make("minigrid").reset(seed=99)[0])
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.array([1, 0, 1])})
    with pytest.raises(ValueError, match="not supported"):
        venv.reset(options={"other": 1})


def run_autoreset(mode, n=3, steps=40):
    """Our VectorEnv against single environments driven by Gymnasium's autoreset rules."""
    venv = neuromod.VectorEnv("ctgraph", n, autoreset_mode=mode, depth=1)
    singles = [neuromod.make("ctgraph", depth=1) for _ in range(n)]
    obs, infos = venv.reset(seed=0)
    for i, e in enumerate(singles):
        o, info = e.reset(seed=i)
        assert np.array_equal(obs[i], o) and infos["state"][i] == info["state"]
    pending = [False] * n
    rng = np.random.default_rng(2)
    ended = 0
    for _ in range(steps):
        actions = rng.integers(0, 3, n)
        obs, rewards, terminated, truncated, infos = venv.step(actions)
        for i, e in enumerate(singles):
            if mode == "next_step" and pending[i]:  # reset instead of stepped
                o, info = e.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, info = e.step(int(actions[i]))
            assert (rewards[i], terminated[i], truncated[i]) == (r, te, tr)
            if mode == "same_step" and (te or tr):
                assert infos["_final_obs"][i] and infos["_final_info"][i]
                assert np.array_equal(infos["final_obs"][i], o)
                assert infos["final_info"]["state"][i] == info["state"]
                o, info = e.reset()
                ended += 1
            elif mode == "same_step" and "_final_obs" in infos:
                assert not infos["_final_obs"][i] and infos["final_obs"][i] is None
            pending[i] = te or tr
            ended += mode == "next_step" and (te or tr)
            assert np.array_equal(obs[i], o)
            assert infos["_state"][i] and infos["state"][i] == info["state"]
        if mode == "next_step":
            assert "final_obs" not in infos
    assert ended > 0


def test_next_step_autoreset_is_the_default():
    assert neuromod.VectorEnv("ctgraph", 2)._autoreset_mode == "next_step"
    run_autoreset("next_step")


def test_same_step_autoreset():
    run_autoreset("same_step")
    with pytest.raises(ValueError, match="autoreset_mode"):
        neuromod.VectorEnv("ctgraph", 2, autoreset_mode="disabled")


def test_numpy_scalars_and_torch_tensors_are_actions():
    env = neuromod.make("ctgraph", depth=2, default_seed=0)
    for action in (np.int64(1), np.int32(1), np.uint8(1), np.array(1)):
        env.reset(seed=0)
        env.step(action)
    with pytest.raises(TypeError, match="integer"):
        env.step(np.float32(1))
    nav = neuromod.make("nav2d")
    nav.reset(seed=0)
    nav.step(np.array([0.1, -0.1], np.float64))
    torch = pytest.importorskip("torch", reason="torch is not installed (python3-torch)")
    env.reset(seed=0)
    want = neuromod.make("ctgraph", depth=2)
    want.reset(seed=0)
    assert env.step(torch.tensor(1))[1:4] == want.step(1)[1:4]
    env.reset(seed=0)
    env.step(torch.tensor([2]))  # one-element tensors too
    env.reset(seed=0)
    with pytest.raises(TypeError, match="integer"):
        env.step(torch.tensor(1.0))
    obs, *_ = nav.step(torch.tensor([0.05, 0.05]))
    assert obs.dtype == np.float32
    nav_venv = neuromod.VectorEnv("nav2d", 2)
    nav_venv.reset(seed=0)
    nav_venv.step(torch.zeros(2, 2))
    venv = neuromod.VectorEnv("ctgraph", 2)
    venv.reset(seed=0)
    venv.step(torch.tensor([1, 2]))


def test_env_pickles_mid_episode_and_continues_identically():
    env = neuromod.make("minigrid", max_steps=30, render_mode="rgb_array")
    env.reset(seed=5)
    for a in (2, 2, 1):
        env.step(a)
    env.np_random.random()
    clone = pickle.loads(pickle.dumps(env))
    deep = copy.deepcopy(env)
    assert clone.config == env.config and clone.render_mode == "rgb_array"
    assert clone.spec.kwargs == env.spec.kwargs
    assert np.array_equal(clone.render(), env.render())
    assert clone.np_random.bit_generator.state == env.np_random.bit_generator.state
    actions = [int(a) for a in np.random.default_rng(3).integers(0, 3, 60)]
    want = trajectory_from_here(env, actions)
    assert trajectory_from_here(clone, actions) == want
    assert trajectory_from_here(deep, actions) == want


def trajectory_from_here(env, actions):
    out = []
    for a in actions:
        obs, r, te, tr, info = env.step(a)
        out.append((obs.tobytes(), r, te, tr))
        if te or tr:
            env.reset()
    return out


def test_vector_env_pickles_with_its_autoreset_state():
    for mode in ("next_step", "same_step"):
        venv = neuromod.VectorEnv("ctgraph", 3, depth=1, autoreset_mode=mode)
        venv.reset(seed=1)
        rng = np.random.default_rng(0)
        for _ in range(5):
            venv.step(rng.integers(0, 3, 3))
        clone = pickle.loads(pickle.dumps(venv))
        assert clone.metadata["autoreset_mode"] == venv.metadata["autoreset_mode"]
        for _ in range(30):
            actions = rng.integers(0, 3, 3)
            a, b = venv.step(actions), clone.step(actions)
            for x, y in zip(a[:4], b[:4]):
                assert np.array_equal(x, y)


def test_state_infos_can_be_left_out():
    venv = neuromod.VectorEnv("ctgraph", 2, state_infos=False)
    _, infos = venv.reset(seed=0)
    assert infos == {} and venv.step(np.array([1, 1]))[4] == {}
    assert "state" in neuromod.VectorEnv("ctgraph", 2).reset(seed=0)[1]
