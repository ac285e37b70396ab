"""Continual World's CW10 with neuromod's C++ learners on Meta-World v2 tasks (thesis §5.5.3).

The thesis's CW10 run (§5.5.3, Table 5.4; tasks §5.9.4) is ten Meta-World v2 tasks learned in
sequence by Gaussian PPO with modulating masks. Meta-World is not a neuromod dependency: with it
installed (`pip install metaworld`), this script runs a CW10 method through
`neuromod.lifelong.run` with the thesis's settings (`neuromod.lifelong.CW10_AGENT`,
`CW10_CURRICULUM`: Table 5.14), PPO and the masks running in C++ and Meta-World stepping in
Python:

    PYTHONPATH=build/python python3 examples/python/continual_world.py \\
        --method mask-lc --out runs/cw10

Methods: mask-ri-d (binary masks), mask-ri-c, mask-lc, mask-blc (continuous masks), ewc-mh, ppo
and ste (the single-task experts forward transfer is measured against). The full budget is
10.24M steps per task (`--steps-per-task` shortens it; a multiple of 5120).

The environment as the reference builds it (dlpbc/mask-lrl 584f785 `deep_rl/component/task.py`
`ContinualWorld`): one fixed goal per task ("deterministic" randomisation), a 500-step time
limit, Box(-1, 1, (4,)) actions clipped to the box (neuromod's learner clips), 39 observations.
neuromod's evaluation reports the mean episode return per task; the thesis reports the success
rate (`info["success"]` at any step of an episode), which `SuccessAsReward` below turns into
the evaluation signal if wanted (it then also becomes the training reward).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import neuromod
import neuromod.lifelong

CW10 = list(neuromod.lifelong.CW10_TASKS)


class TimeLimit:
    """Truncates episodes after `max_steps` steps (Meta-World never terminates by itself) and
    gives the Gymnasium 5-tuple for the old Gym 4-tuple API."""

    def __init__(self, env, max_steps: int = 500):
        self.env, self.max_steps, self.t = env, max_steps, 0
        self.action_space = env.action_space
        self.observation_space = neuromod.Box(-np.inf, np.inf, env.observation_space.shape,
                                              np.float32)

    def reset(self, seed=None):
        self.t = 0
        out = self.env.reset(seed=seed) if seed is not None else self.env.reset()
        return out if isinstance(out, tuple) else (out, {})

    def step(self, action):
        out = self.env.step(action)
        if len(out) == 4:  # old Gym API: (obs, reward, done, info)
            obs, reward, done, info = out
            terminated, truncated = False, bool(done)
        else:
            obs, reward, terminated, truncated, info = out
        self.t += 1
        return obs, reward, terminated, truncated or self.t >= self.max_steps, info


class SuccessAsReward:
    """Rewards 1 on the first step of an episode where `info["success"]` is set, else 0: the
    episode return is then the thesis's success metric."""

    def __init__(self, env):
        self.env, self.done_once = env, False
        self.observation_space, self.action_space = env.observation_space, env.action_space

    def reset(self, seed=None):
        self.done_once = False
        return self.env.reset(seed=seed)

    def step(self, action):
        obs, _, terminated, truncated, info = self.env.step(action)
        reward = 1.0 if info.get("success") and not self.done_once else 0.0
        self.done_once = self.done_once or bool(info.get("success"))
        return obs, reward, terminated, truncated, info


def metaworld_task(name: str, seed: int = 0, success_reward: bool = False):
    """A factory for one Meta-World v2 task as Continual World builds it (one fixed goal)."""

    def factory():
        import metaworld  # noqa: PLC0415 - optional, only for this example

        ml1 = metaworld.ML1(name, seed=seed)
        env = ml1.train_classes[name]()
        env.set_task(ml1.train_tasks[0])
        env = TimeLimit(env, max_steps=500)
        return SuccessAsReward(env) if success_reward else env

    return factory


def curriculum(task_factories, names, method, out: str, seeds: int = 1, **overrides):
    """Runs the curriculum with the CW10 settings (`overrides` replace curriculum keywords, e.g.
    steps_per_task); returns neuromod.lifelong.run's result."""
    settings = {**neuromod.lifelong.CW10_CURRICULUM, **overrides}
    return neuromod.lifelong.run(task_factories, method=method, out=out, seeds=seeds,
                                 task_names=names, agent=neuromod.lifelong.CW10_AGENT,
                                 method_overrides=neuromod.lifelong.CW10_METHOD_OVERRIDES,
                                 **settings)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", nargs="+", default=["mask-lc"])
    parser.add_argument("--steps-per-task", type=int,
                        default=neuromod.lifelong.CW10_CURRICULUM["steps_per_task"])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--tasks", type=int, default=10, help="first N tasks of CW10")
    parser.add_argument("--success-reward", action="store_true",
                        help="train and evaluate on the success signal (the thesis's metric)")
    parser.add_argument("--out", default="runs/cw10")
    args = parser.parse_args(argv)
    try:
        import metaworld  # noqa: F401, PLC0415
    except ImportError:
        print("Meta-World is not installed (pip install metaworld); this example needs it.",
              file=sys.stderr)
        return 2
    names = CW10[: args.tasks]
    result = curriculum([metaworld_task(n, success_reward=args.success_reward) for n in names],
                        names, args.method, args.out, args.seeds,
                        steps_per_task=args.steps_per_task)
    print(result["report"]["markdown"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
