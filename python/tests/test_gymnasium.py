"""neuromod against the real Gymnasium (1.x): gymnasium.make / make_vec, Gymnasium's own
environment checker on every registered environment (with and without render_mode="rgb_array"),
neuromod.VectorEnv as a gymnasium.vector.VectorEnv matching SyncVectorEnv step for step in both
autoreset modes, and Gymnasium's vector wrappers on it.

These tests use the installed `gymnasium` (or the checkout NEUROMOD_GYMNASIUM names; see
conftest.py) and are skipped without it. Nothing here stands in for Gymnasium.
"""

import warnings

import numpy as np
import pytest

import neuromod

ENVS = [e for e in neuromod.environment_names() if e != "python"]

# Gymnasium's checker warnings that describe a space, not a broken contract: unbounded Box
# observations and a Box action space that is not [-1, 1].
BENIGN_WARNINGS = ("infinity", "symmetric and normalized space")


def checked_warnings(record):
    return [str(w.message) for w in record
            if not any(b in str(w.message) for b in BENIGN_WARNINGS)]


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("name", ENVS)
def test_make_and_check_env_on_every_environment(gymnasium, name, render_mode):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        env = gymnasium.make(neuromod.gym.env_id(name), render_mode=render_mode)
        assert isinstance(env.unwrapped, neuromod.Env) and isinstance(env.unwrapped, gymnasium.Env)
        assert isinstance(env.unwrapped.spec, gymnasium.envs.registration.EnvSpec)
        assert env.unwrapped.spec.id == f"neuromod/{name}-v0"
        assert env.render_mode == render_mode
        # Through gymnasium.make's wrappers (PassiveEnvChecker, OrderEnforcing).
        obs, info = env.reset(seed=0)
        assert obs in env.observation_space and isinstance(info, dict)
        for _ in range(5):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
        if render_mode == "rgb_array":
            frame = env.render()
            assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
        check_env(env.unwrapped)  # raises on any failed check
        env.close()
    assert checked_warnings(record) == []


def test_spec_of_neuromod_make_is_gymnasiums_and_makes_the_same_env(gymnasium):
    env = neuromod.make("ctgraph", depth=3, goal=2)
    assert type(env.spec) is gymnasium.envs.registration.EnvSpec
    assert env.spec.id == "neuromod/ctgraph-v0" and env.spec.kwargs == {"depth": 3, "goal": 2}
    again = env.spec.make()  # gymnasium.make(spec): a wrapped copy with the same config
    assert again.unwrapped.config == env.config


def test_np_random_is_gymnasiums_generator_for_the_seed(gymnasium):
    from gymnasium.utils import seeding

    env = gymnasium.make("neuromod/ctgraph-v0")
    env.reset(seed=42)
    expected, seed = seeding.np_random(42)
    assert env.unwrapped.np_random.bit_generator.state == expected.bit_generator.state
    assert env.unwrapped.np_random_seed == seed == 42
    assert env.np_random_seed == 42  # through the wrappers


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
@pytest.mark.parametrize("name", ENVS)
def test_vector_env_matches_sync_vector_env_step_for_step(gymnasium, name, mode):
    from gymnasium.utils.env_checker import data_equivalence
    from gymnasium.vector import AutoresetMode, SyncVectorEnv

    flags = {"ctgraph": {"depth": 2}, "minigrid": {"max_steps": 20}}.get(name, {})
    n = 4
    ours = neuromod.VectorEnv(name, n, autoreset_mode=mode, **flags)
    gym_mode = AutoresetMode.NEXT_STEP if mode == "next_step" else AutoresetMode.SAME_STEP
    sync = SyncVectorEnv([lambda: neuromod.make(name, **flags) for _ in range(n)],
                         autoreset_mode=gym_mode)
    assert ours.metadata["autoreset_mode"] is gym_mode
    assert neuromod.VectorEnv(name, 1, autoreset_mode=gym_mode, **flags)._autoreset_mode == mode
    assert ours.action_space == sync.action_space
    assert ours.observation_space == sync.observation_space
    for a, b in zip(ours.reset(seed=5), sync.reset(seed=5), strict=True):
        assert data_equivalence(a, b, exact=True)
    ours.action_space.seed(1)
    ended = 0
    for t in range(150):
        actions = ours.action_space.sample()
        got, want = ours.step(actions), sync.step(actions)
        for k, (a, b) in enumerate(zip(got, want, strict=True)):
            assert data_equivalence(a, b, exact=True), (name, mode, t, k, a, b)
        ended += int(np.sum(got[2] | got[3]))
        if mode == "same_step" and np.any(got[2] | got[3]):
            assert set(got[4]) >= {"final_obs", "_final_obs", "final_info", "_final_info"}
    # An unseeded reset continues the copies' streams in both.
    for a, b in zip(ours.reset(), sync.reset(), strict=True):
        assert data_equivalence(a, b, exact=True)
    if name in ("ctgraph", "minigrid"):
        assert ended > 0, "no episode ended: the autoreset paths were not exercised"


def test_vector_env_is_a_gymnasium_vector_env(gymnasium):
    from gymnasium.vector import AutoresetMode

    venv = neuromod.VectorEnv("ctgraph", 3, depth=2)
    assert isinstance(venv, gymnasium.vector.VectorEnv)
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert "rgb_array" in venv.metadata["render_modes"]
    assert isinstance(venv.spec, gymnasium.envs.registration.EnvSpec)
    assert venv.render_mode is None and venv.unwrapped is venv and not venv.closed
    assert isinstance(venv.single_action_space, gymnasium.spaces.Discrete)
    assert isinstance(venv.action_space, gymnasium.spaces.MultiDiscrete)
    venv.reset(seed=7)
    assert venv.np_random_seed == 7
    assert venv.np_random.bit_generator.state == np.random.default_rng(7).bit_generator.state
    assert venv.get_attr("spec") == (venv.spec,) * 3
    assert venv.get_attr("observation_space") == (venv.single_observation_space,) * 3
    assert len(venv.call("get_state")) == 3
    with pytest.raises(AttributeError, match="share"):
        venv.get_attr("no_such_thing")
    venv.close()
    assert venv.closed


def test_make_vec_uses_the_cpp_vector_env_and_sync_mode_works(gymnasium):
    from gymnasium.utils.env_checker import data_equivalence

    venv = gymnasium.make_vec("neuromod/ctgraph-v0", num_envs=3, depth=2)
    assert isinstance(venv, neuromod.VectorEnv) and venv.num_envs == 3
    assert venv.spec.id == "neuromod/ctgraph-v0"
    sync = gymnasium.make_vec("neuromod/ctgraph-v0", num_envs=3, vectorization_mode="sync",
                              depth=2)
    assert isinstance(sync, gymnasium.vector.SyncVectorEnv)
    for a, b in zip(venv.reset(seed=1), sync.reset(seed=1), strict=True):
        assert data_equivalence(a, b, exact=True)
    for _ in range(20):
        actions = venv.action_space.sample()
        for a, b in zip(venv.step(actions), sync.step(actions), strict=True):
            assert data_equivalence(a, b, exact=True)
    same = gymnasium.make_vec("neuromod/ctgraph-v0", num_envs=2, autoreset_mode="same_step")
    assert same.metadata["autoreset_mode"] is gymnasium.vector.AutoresetMode.SAME_STEP
    drawn = gymnasium.make_vec("neuromod/minigrid-v0", num_envs=2, render_mode="rgb_array")
    drawn.reset(seed=0)
    frames = drawn.render()
    assert len(frames) == 2 and all(f.dtype == np.uint8 and f.shape[2] == 3 for f in frames)


def test_make_vec_async_pickles_neuromod_environments(gymnasium):
    venv = gymnasium.make_vec("neuromod/ctgraph-v0", num_envs=2, vectorization_mode="async",
                              depth=2)
    try:
        obs, _ = venv.reset(seed=0)
        assert obs.shape == (2, 12, 12)
        venv.step(np.array([1, 1]))
    finally:
        venv.close()


def test_vector_wrappers_accept_the_vector_env(gymnasium):
    from gymnasium.wrappers.vector import FlattenObservation, NormalizeReward, RecordEpisodeStatistics

    n = 4
    stats = RecordEpisodeStatistics(neuromod.VectorEnv("ctgraph", n, depth=2))
    stats.reset(seed=0)
    returns, lengths, previous_done = np.zeros(n), np.zeros(n, int), np.zeros(n, bool)
    recorded = 0
    stats.action_space.seed(0)
    for _ in range(100):
        _, rewards, terminated, truncated, infos = stats.step(stats.action_space.sample())
        returns[previous_done], lengths[previous_done] = 0, 0  # next-step reset
        returns[~previous_done] += rewards[~previous_done]
        lengths[~previous_done] += 1
        previous_done = terminated | truncated
        if previous_done.any():
            assert np.array_equal(infos["_episode"], previous_done)
            np.testing.assert_allclose(infos["episode"]["r"][previous_done], returns[previous_done])
            assert np.array_equal(infos["episode"]["l"][previous_done], lengths[previous_done])
            recorded += int(previous_done.sum())
    assert recorded > 0 and stats.episode_count == recorded

    normalized = NormalizeReward(neuromod.VectorEnv("ctgraph", n, depth=2))
    normalized.reset(seed=0)
    for _ in range(20):
        rewards = normalized.step(normalized.action_space.sample())[1]
        assert rewards.shape == (n,) and np.all(np.isfinite(rewards))

    flat = FlattenObservation(neuromod.VectorEnv("ctgraph", n, depth=2))
    obs, _ = flat.reset(seed=0)
    assert obs.shape == (n, 144) and flat.observation_space.shape == (n, 144)
    assert flat.step(flat.action_space.sample())[0].shape == (n, 144)
