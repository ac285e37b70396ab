"""The Continual World example's wrappers and curriculum (Box actions, Gaussian PPO with the CW10
settings), on a small stand-in for a Meta-World task (Box(-1, 1, (4,)) actions, 39 float64
observations, the old Gym 4-tuple step, no terminal state) written here, since Meta-World is not
installed."""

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


def test_cw10_is_the_thesis_v2_task_list():
    assert continual_world.CW10 == [
        "hammer-v2", "push-wall-v2", "faucet-close-v2", "push-back-v2", "stick-pull-v2",
        "handle-press-side-v2", "push-v2", "shelf-place-v2", "window-close-v2",
        "peg-unplug-side-v2"]


def test_time_limit_truncates_the_old_gym_api():
    env = continual_world.TimeLimit(FakeReach([0, 0, 0]), 3)
    env.reset(seed=0)
    flags = [env.step(np.zeros(4, np.float32))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_success_as_reward_pays_once_per_episode():
    env = continual_world.SuccessAsReward(continual_world.TimeLimit(FakeReach([0, 0, 0]), 5))
    env.reset()
    rewards = [env.step(np.zeros(4, np.float32))[1] for _ in range(3)]  # at the target already
    assert rewards == [1.0, 0.0, 0.0]


def test_cw_style_curriculum_runs_on_box_actions(tmp_path):
    tasks = [lambda t=t: continual_world.TimeLimit(FakeReach(t), max_steps=50)
             for t in ([0.5, 0, 0], [0, 0.5, 0])]
    # The CW10 settings with a short budget: one 5120-step iteration per task.
    result = continual_world.curriculum(tasks, ["reach-x", "reach-y"], "mask-lc",
                                        str(tmp_path / "cw"), steps_per_task=5120,
                                        eval_interval=1, eval_episodes=2)
    assert [r["status"] for r in result["runs"]] == ["completed"]
    assert result["report"]["tables"][0]["rows"][0]["Method"] == "mask-lc"
    assert (tmp_path / "cw" / "mask-lc" / "seed0" / "eval.csv").read_text().startswith(
        "iteration,env_steps,task,reach-x,reach-y")


def test_main_without_metaworld_says_so(capsys):
    try:
        import metaworld  # noqa: F401
        pytest.skip("metaworld is installed")
    except ImportError:
        pass
    assert continual_world.main(["--tasks", "1"]) == 2
    assert "Meta-World is not installed" in capsys.readouterr().err
