"""The Continual World example's wrappers and curriculum, on a small stand-in for a Meta-World
task (Box(-1, 1, (4,)) actions, 39 float64 observations, the old Gym 4-tuple step, no terminal
state) written here, since Meta-World is not installed."""

import pathlib
import sys

import numpy as np
import pytest

import neuromod

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"))
import continual_world  # noqa: E402


class FakeReach:
    """Move a point towards a target with 4-dim actions (the 4th is the gripper, ignored)."""

    def __init__(self, target):
        self.target = np.asarray(target, np.float64)
        self.observation_space = neuromod.Box(-np.inf, np.inf, (39,), np.float64)
        self.action_space = neuromod.Box(-1.0, 1.0, (4,), np.float32)

    def reset(self, seed=None):
        self.pos = np.zeros(3)
        return self._obs()

    def _obs(self):
        o = np.zeros(39)
        o[:3], o[3:6] = self.pos, self.target
        return o

    def step(self, action):
        assert action.shape == (4,) and action.dtype == np.float32
        self.pos = np.clip(self.pos + 0.05 * action[:3], -1, 1)
        distance = float(np.linalg.norm(self.pos - self.target))
        return self._obs(), -distance, False, {"success": distance < 0.05}


def test_discretised_actions_cover_the_box_grid():
    env = continual_world.DiscretisedActions(FakeReach([0.5, 0, 0]), levels=3)
    assert env.action_space.n == 81
    assert np.array_equal(env.table[0], [-1, -1, -1, -1])
    assert np.array_equal(env.table[80], [1, 1, 1, 1])
    assert np.array_equal(env.table[40], [0, 0, 0, 0])  # the middle of the grid
    assert np.array_equal(env.table[1], [-1, -1, -1, 0])  # row-major: last dimension fastest


def test_time_limit_truncates_the_old_gym_api():
    env = continual_world.TimeLimit(continual_world.DiscretisedActions(FakeReach([0, 0, 0])), 3)
    env.reset(seed=0)
    flags = [env.step(40)[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_cw_style_curriculum_runs(tmp_path):
    tasks = [lambda t=t: continual_world.TimeLimit(
        continual_world.DiscretisedActions(FakeReach(t)), max_steps=50)
        for t in ([0.5, 0, 0], [0, 0.5, 0])]
    result = continual_world.curriculum(tasks, ["reach-x", "reach-y"], "mask-blc", 512,
                                        str(tmp_path / "cw"), eval_episodes=2)
    assert [r["status"] for r in result["runs"]] == ["completed"]
    assert result["report"]["tables"][0]["rows"][0]["Method"] == "mask-blc"
    assert (tmp_path / "cw" / "mask-blc" / "seed0" / "eval.csv").read_text().startswith(
        "iteration,env_steps,task,reach-x,reach-y")


def test_main_without_metaworld_says_so(capsys):
    try:
        import metaworld  # noqa: F401
        pytest.skip("metaworld is installed")
    except ImportError:
        pass
    assert continual_world.main(["--tasks", "1"]) == 2
    assert "Meta-World is not installed" in capsys.readouterr().err
