"""neuromod's C++ learners on environments written in Python (neuromod.lifelong)."""

import json

import numpy as np
import pytest

import neuromod
import neuromod.lifelong


class Chain:
    """A 5-state chain written in Python: start in the middle (state 2), action 0 moves left and
    1 right; reaching either end terminates, with reward 1 only at the task's goal end; a
    12-step time limit truncates."""

    def __init__(self, goal, fail_at_step=None):
        self.goal = goal
        self.fail_at_step = fail_at_step
        self.observation_space = neuromod.Box(0.0, 1.0, (5,), np.float32)
        self.action_space = neuromod.Discrete(2)
        self.steps = 0

    def _obs(self):
        o = np.zeros(5, np.float32)
        o[self.s] = 1.0
        return o

    def reset(self, seed=None):
        self.s, self.t = 2, 0
        return self._obs(), {}

    def step(self, a):
        self.steps += 1
        if self.fail_at_step is not None and self.steps >= self.fail_at_step:
            raise ValueError("the chain broke")
        self.s += 1 if a == 1 else -1
        self.t += 1
        terminated = self.s in (0, 4)
        return self._obs(), float(self.s == self.goal), terminated, self.t >= 12 and not terminated, {}


TASKS = [lambda: Chain(goal=4), lambda: Chain(goal=0)]
OPTIONS = dict(steps_per_task=2048, seeds=1, eval_interval=2, eval_episodes=4)


@pytest.fixture(scope="module")
def chain_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("chain") / "run"
    result = neuromod.lifelong.run(TASKS, method=["mask-blc", "ppo"], out=out, **OPTIONS)
    return out, result


def test_mask_blc_learns_both_tasks_and_keeps_them(chain_run):
    out, result = chain_run
    assert {r["status"] for r in result["runs"]} == {"completed"}
    blc = json.loads((out / "mask-blc/seed0/summary.json").read_text())
    ppo = json.loads((out / "ppo/seed0/summary.json").read_text())
    assert blc["env_steps"] == ppo["env_steps"] == 2 * 2048
    # The optimal greedy return is 1 on each task; masks keep task 0 while learning task 1.
    assert blc["final_eval"] == [1.0, 1.0]
    # Plain PPO learns the last task; the two goals conflict, so it cannot also keep task 0.
    assert ppo["final_eval"][1] == 1.0 and ppo["final_eval"][0] == 0.0
    rows = [r for r in result["report"]["tables"][0]["rows"]]
    assert {r["Method"] for r in rows} == {"mask-blc", "ppo"}


def test_agent_of_a_python_curriculum_acts_per_task(chain_run):
    out, _ = chain_run
    agent = neuromod.lifelong.load_agent(out / "mask-blc" / "seed0", tasks=TASKS)
    start = np.eye(5, dtype=np.float32)[2]
    assert agent.act(start, task=0) == 1  # goal at the right end
    assert agent.act(start, task=1) == 0  # goal at the left end
    assert neuromod.report(out, plots=False)["summaries"]["mask-blc"][0]["final_eval"] == [1.0, 1.0]


def test_python_errors_fail_the_run_cleanly(tmp_path):
    broken = [lambda: Chain(goal=4, fail_at_step=100)]
    with pytest.raises(RuntimeError, match="the chain broke"):
        neuromod.lifelong.run(broken, method="ppo", out=tmp_path / "broken", **OPTIONS)
    status = json.loads((tmp_path / "broken/ppo/seed0/status.json").read_text())
    assert status["status"] == "failed" and "python:task0" in status["message"]


def test_bad_tasks_raise_before_running(tmp_path):
    with pytest.raises(TypeError, match="callable"):
        neuromod.lifelong.run([Chain(0)], out=tmp_path / "a", **OPTIONS)
    with pytest.raises(ValueError, match="at least one"):
        neuromod.lifelong.run([], out=tmp_path / "b", **OPTIONS)

    with pytest.raises(ValueError, match="not a multiple"):
        neuromod.lifelong.run(TASKS, method="ppo", out=tmp_path / "d",
                              **{**OPTIONS, "steps_per_task": 1000})
    assert not (tmp_path / "d").exists()
    with pytest.raises(ValueError, match="not a registered Python task"):
        neuromod.make("python", overrides={"factory": "nothing"})


class Reach:
    """A Box-action task written in Python: one-step episodes from the observation (target, 1);
    the action a in [-1, 1] earns -(a - target)^2."""

    def __init__(self, target):
        self.target = target
        self.observation_space = neuromod.Box(-10.0, 10.0, (2,), np.float32)
        self.action_space = neuromod.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, seed=None):
        return np.array([self.target, 1.0], np.float32), {}

    def step(self, a):
        a = np.asarray(a, np.float32).reshape(1)
        assert -1.0 <= a[0] <= 1.0, "actions reach the environment clipped to the Box"
        reward = -float((a[0] - self.target) ** 2)
        return np.array([self.target, 1.0], np.float32), reward, True, False, {}


def test_box_action_tasks_run_every_continuous_method(tmp_path):
    agent = {"ppo": {"learning_rate": 1e-2, "rollout_length": 32, "num_mini_batches": 4,
                     "entropy_weight": 0.0, "ppo_ratio_clip": 0.2, "observation_scale": 1.0},
             # The reference's observation statistics run over the whole curriculum, so a
             # learned task's inputs shift while the next trains; off here to test the masks.
             "continuous": {"hidden_sizes": [16, 16], "eval_actions": "mean",
                            "normalize_observations": False}}
    methods = ["mask-ri-c", "mask-ri-d", "mask-lc", "ewc-mh", "ppo", "ste"]
    result = neuromod.lifelong.run([lambda: Reach(0.6), lambda: Reach(-0.6)], method=methods,
                                   out=tmp_path / "reach", steps_per_task=32 * 2 * 100, seeds=1,
                                   num_workers=2, eval_interval=20, eval_episodes=4, agent=agent,
                                   method_overrides={"mask-lc": {"mask_type": "continuous"}})
    assert result["report"]["markdown"]
    assert [r["status"] for r in result["runs"]] == ["completed"] * len(methods)
    # Mask RI_C learns both targets and keeps the first: the last evaluation row's returns
    # (one-step episodes, −(clip(mean) − target)²) beat the untrained −0.36 for both tasks (the
    # best mean under the Box clipping is ≈ ±1, i.e. −0.16).
    rows = (tmp_path / "reach/mask-ri-c/seed0/eval.csv").read_text().strip().splitlines()
    header = rows[0].split(",")
    last = dict(zip(header, rows[-1].split(",")))
    for task in ("task0", "task1"):
        assert float(last[task]) > -0.25, (task, last)


def test_cw10_settings_are_the_thesis_table_and_the_cheetah_preset():
    agent = neuromod.lifelong.CW10_AGENT
    assert agent["ppo"]["learning_rate"] == 5e-4 and agent["ppo"]["gae_tau"] == 0.97
    assert agent["ppo"]["entropy_weight"] == 5e-3 and agent["ppo"]["rollout_length"] == 5120
    assert agent["ppo"]["num_mini_batches"] == 160 and agent["ppo"]["optimization_epochs"] == 16
    assert agent["continuous"]["hidden_sizes"] == [128, 128]
    assert neuromod.lifelong.CW10_CURRICULUM["steps_per_task"] == 2000 * 5120
    assert len(neuromod.lifelong.CW10_TASKS) == 10
    assert all(t.endswith("-v2") for t in neuromod.lifelong.CW10_TASKS)
    yaml = pytest.importorskip("yaml")
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[2]
    preset = yaml.safe_load((root / "configs/experiments/cheetah-curriculum.yaml").read_text())
    assert preset["agent"] == agent
    assert preset["method_overrides"] == neuromod.lifelong.CW10_METHOD_OVERRIDES
