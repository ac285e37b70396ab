"""Continual World (CW10) style curricula with neuromod's C++ learners on Meta-World tasks.

The thesis (§5.6, future work) points at robotic manipulation curricula; Continual World's CW10
is ten Meta-World tasks learned in sequence. Meta-World is not a neuromod dependency: with it
installed (`pip install metaworld`), this script trains mask-blc (or any curriculum method) on
CW10 through `neuromod.lifelong.run`, PPO and the masks running in C++ and Meta-World stepping
in Python.

    PYTHONPATH=build/python python3 examples/python/continual_world.py \
        --method mask-blc --steps-per-task 512000 --out runs/cw10

Two adaptations a user needs, both below:
- Meta-World's actions are Box(-1, 1, (4,)); neuromod's curriculum methods act in Discrete
  spaces (Ch. 5's PPO has categorical heads), so `DiscretisedActions` maps each of
  `levels ** 4` discrete actions to a point of a grid over the box (levels = 3: 81 actions).
- Meta-World episodes have no terminal state; `TimeLimit` truncates them at 500 steps (CW10's
  limit) and reports success in `info["success"]`.
Observations (39 floats) are read as float32 with observation_scale 1.0 (lifelong.run's default
for float observations).
"""

from __future__ import annotations

import argparse
import itertools
import sys

import numpy as np

import neuromod
import neuromod.lifelong

# Continual World's CW10 sequence (Wołczyk et al. 2021), in order.
CW10 = ["hammer-v1", "push-wall-v1", "faucet-close-v1", "push-back-v1", "stick-pull-v1",
        "handle-press-side-v1", "push-v1", "shelf-place-v1", "window-close-v1", "peg-unplug-side-v1"]


class DiscretisedActions:
    """A Gymnasium-style wrapper giving a Box-action environment `levels ** dims` discrete
    actions: action k is the k-th point (row-major) of a grid of `levels` values per dimension."""

    def __init__(self, env, levels: int = 3):
        self.env = env
        low = np.broadcast_to(np.asarray(env.action_space.low, np.float32), env.action_space.shape)
        high = np.broadcast_to(np.asarray(env.action_space.high, np.float32), env.action_space.shape)
        axes = [np.linspace(lo, hi, levels, dtype=np.float32) for lo, hi in zip(low.ravel(), high.ravel())]
        self.table = np.array(list(itertools.product(*axes)), dtype=np.float32)
        self.observation_space = neuromod.Box(-np.inf, np.inf, env.observation_space.shape, np.float32)
        self.action_space = neuromod.Discrete(len(self.table))

    def reset(self, seed=None):
        out = self.env.reset(seed=seed) if seed is not None else self.env.reset()
        return out if isinstance(out, tuple) else (out, {})

    def step(self, action):
        return self.env.step(self.table[int(action)].reshape(self.env.action_space.shape))


class TimeLimit:
    """Truncates episodes after `max_steps` steps (Meta-World never terminates by itself)."""

    def __init__(self, env, max_steps: int = 500):
        self.env, self.max_steps, self.t = env, max_steps, 0
        self.observation_space, self.action_space = env.observation_space, env.action_space

    def reset(self, seed=None):
        self.t = 0
        return self.env.reset(seed=seed)

    def step(self, action):
        out = self.env.step(action)
        if len(out) == 4:  # old Gym API: (obs, reward, done, info)
            obs, reward, done, info = out
            terminated, truncated = False, bool(done)
        else:
            obs, reward, terminated, truncated, info = out
        self.t += 1
        return obs, reward, terminated, truncated or self.t >= self.max_steps, info


def metaworld_task(name: str, seed: int = 0):
    """A factory for one Meta-World task as Continual World builds it (one fixed goal)."""

    def factory():
        import metaworld  # noqa: PLC0415 - optional, only for this example

        ml1 = metaworld.ML1(name, seed=seed)
        env = ml1.train_classes[name]()
        env.set_task(ml1.train_tasks[0])
        return TimeLimit(DiscretisedActions(env), max_steps=500)

    return factory


def curriculum(task_factories, names, method: str, steps_per_task: int, out: str,
               seeds: int = 1, eval_episodes: int = 10):
    """Runs the curriculum; returns neuromod.lifelong.run's result."""
    return neuromod.lifelong.run(task_factories, method=method, steps_per_task=steps_per_task,
                                 out=out, seeds=seeds, task_names=names, eval_interval=10,
                                 eval_episodes=eval_episodes, eval_max_episode_steps=500)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="mask-blc")
    parser.add_argument("--steps-per-task", type=int, default=512000)
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--tasks", type=int, default=10, help="first N tasks of CW10")
    parser.add_argument("--out", default="runs/cw10")
    args = parser.parse_args(argv)
    try:
        import metaworld  # noqa: F401, PLC0415
    except ImportError:
        print("Meta-World is not installed (pip install metaworld); this example needs it.",
              file=sys.stderr)
        return 2
    names = CW10[: args.tasks]
    result = curriculum([metaworld_task(n) for n in names], names, args.method,
                        args.steps_per_task, args.out, args.seeds)
    print(result["report"]["markdown"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
