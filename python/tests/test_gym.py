"""The import-guarded Gymnasium path: without gymnasium, register_all raises ImportError saying
what to install and neuromod works with its own spaces; with the real gymnasium (see
conftest.py), every environment registers (test_gymnasium.py checks them against it)."""

import pytest

import neuromod
import neuromod.gym


def test_without_gymnasium_register_all_says_what_to_install():
    if neuromod.gym.gymnasium_available():
        pytest.skip("gymnasium is installed")
    with pytest.raises(ImportError, match="needs the gymnasium package"):
        neuromod.gym.register_all()
    assert isinstance(neuromod.make("ctgraph").action_space, neuromod.Discrete)


def test_register_all_registers_every_environment(gymnasium):
    ids = neuromod.gym.register_all()
    names = [n for n in neuromod.environment_names() if n != "python"]
    assert ids == [f"neuromod/{n}-v0" for n in names]
    for gid in ids:
        spec = gymnasium.spec(gid)
        assert spec.entry_point is not None and spec.vector_entry_point is not None
    env = gymnasium.make("neuromod/ctgraph-v0", depth=2)
    assert isinstance(env.unwrapped, neuromod.Env)
    assert isinstance(env.observation_space, gymnasium.spaces.Box)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete) and env.action_space.n == 3
