"""Hostile input through the Python API: errors raise exceptions naming the problem; none kills
the interpreter or is silently replaced by a default."""

import math

import pytest

import neuromod


def test_config_files_that_are_not_mappings_raise(tmp_path):
    listed = tmp_path / "list.yaml"
    listed.write_text("[1, 2]\n")
    with pytest.raises(ValueError, match="list.yaml"):
        neuromod.make("ctgraph", config=str(listed))


def test_cyclic_yaml_and_cyclic_dicts_raise(tmp_path):
    cyclic = tmp_path / "cyclic.yaml"
    cyclic.write_text("graph_shape: &a [*a]\n")
    with pytest.raises(ValueError, match="nested deeper"):
        neuromod.make("ctgraph", config=str(cyclic))
    d = {}
    d["graph_shape"] = d
    # make() deep-copies in Python first (RecursionError); the C++ conversion refuses the depth
    # itself for every other way in (ValueError) — the interpreter survives either way.
    with pytest.raises((ValueError, RecursionError)):
        neuromod.make("ctgraph", config=d)
    with pytest.raises(ValueError, match="nested deeper"):
        neuromod.make("ctgraph", overrides={"graph_shape": d})


def test_vector_env_copies_must_be_whole():
    with pytest.raises(TypeError):
        neuromod.VectorEnv("ctgraph", 2.5)


def test_set_state_refuses_non_finite_positions():
    env = neuromod.make("nav2d")
    env.reset(seed=0)
    state = env.get_state()
    state["position"] = [math.nan, 0.0]
    with pytest.raises(ValueError, match="finite"):
        env.set_state(state)


def test_load_agent_of_a_run_without_tasks_raises(tmp_path):
    (tmp_path / "experiment.yaml").write_text("kind: curriculum\nmethods: [ppo]\ntasks: []\n")
    seed = tmp_path / "ppo" / "seed0"
    seed.mkdir(parents=True)
    (seed / "config.yaml").write_text("method: ppo\nseed: 0\nmethod_config: {}\n")
    with pytest.raises(ValueError, match="tasks"):
        neuromod.load_agent(str(seed))


def _compiled_base(cls):
    return next(b for b in cls.__mro__ if b.__module__ == "neuromod._neuromod")


@pytest.mark.parametrize("cls", [neuromod.Env, neuromod.VectorEnv, neuromod.Agent])
def test_members_of_an_uninitialised_instance_raise_instead_of_crashing(cls):
    # `cls.__new__(cls)` skips __init__, so the C++ object does not exist; every compiled member
    # (taken from the compiled base, past the Python overrides) must refuse with TypeError — they
    # used to run on uninitialised storage and kill the process.
    obj = cls.__new__(cls)
    base = _compiled_base(cls)
    names = [n for n in vars(base) if not n.startswith("__") and n != "_pybind11_conduit_v1_"]
    assert {"render", "step", "reset"} <= set(names) or {"act", "method"} <= set(names)
    for name in names:
        with pytest.raises(TypeError, match="not initialised"):
            member = vars(base)[name].__get__(obj, cls)  # properties raise here
            if name in ("step", "act", "action_probabilities"):
                member(0)
            elif name == "_save_agent":
                member("unused")
            elif name in ("set_state", "_restore_pickle_state"):
                member({})
            else:
                member()
