"""neuromod's C++ lifelong learners on Python environments.

    import neuromod.lifelong
    result = neuromod.lifelong.run(
        tasks=[lambda: MyEnv(goal=0), lambda: MyEnv(goal=1)],   # Gymnasium-style factories
        method="mask-blc", steps_per_task=51200, out="runs/my-curriculum")

Each task is a factory returning a Gymnasium-style environment (`reset(seed=...) -> (obs, info)`,
`step(a) -> (obs, reward, terminated, truncated, info)`, `observation_space`, `action_space`;
the old Gym 4-tuple `step` is accepted too). The curriculum protocol (thesis §5.5), PPO, the
masks and EWC run in C++ and call the environments only for reset/step (with the GIL). The run
directory, report and agents are those of `neuromod run`: `neuromod.report(out)`,
`neuromod.lifelong.load_agent(out/method/seedK, tasks=...)`.

Observation spaces must be Box (float observations are read as float32, uint8 stays uint8);
action spaces Discrete (categorical PPO) or Box (Gaussian PPO, thesis §5.5.3: every method —
ppo, ste, ewc-mh, mask-ri-d, mask-ri-c, mask-lc, mask-blc — takes its `continuous:` settings;
`CW10_AGENT` and `CW10_CURRICULUM` are the Continual World settings of thesis Table 5.14). All
tasks must share both spaces.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from . import _neuromod
from . import runs as _runs

__all__ = ["run", "load_agent", "describe_space", "CW10_AGENT", "CW10_CURRICULUM", "CW10_TASKS",
           "CW10_METHOD_OVERRIDES"]

# Continual World's CW10 sequence as the thesis ran it (§5.9.4: the Meta-World v2 tasks; reference
# dlpbc/mask-lrl 584f785 env_configs/continualworld_10.json).
CW10_TASKS = ["hammer-v2", "push-wall-v2", "faucet-close-v2", "push-back-v2", "stick-pull-v2",
              "handle-press-side-v2", "push-v2", "shelf-place-v2", "window-close-v2",
              "peg-unplug-side-v2"]

# The CW10 learner (thesis Table 5.14, Table 5.17, §5.9.3; reference train_continualworld.py):
# the method config every CW10 method shares (`agent=`), for a Box action space.
CW10_AGENT = {
    "ppo": {"learning_rate": 5e-4, "gamma": 0.99, "use_gae": True, "gae_tau": 0.97,
            "entropy_weight": 5e-3, "ppo_ratio_clip": 0.2, "gradient_clip": 5.0,
            "rollout_length": 5120, "num_mini_batches": 160, "optimization_epochs": 16,
            "reference_batcher": True, "observation_scale": 1.0},
    "continuous": {"hidden_sizes": [128, 128], "activation": "tanh", "log_std": "head",
                   "log_std_min": -0.6931, "log_std_max": 0.4055,
                   "normalize_observations": True, "normalize_rewards": True,
                   "eval_actions": "sample", "reference_adam_drift": True},
}
# Per-method settings: continuous masks for LC/BLC (mask-ri-c/-d carry theirs), EWC's λ and α.
CW10_METHOD_OVERRIDES = {
    "mask-lc": {"mask_type": "continuous"},
    "mask-blc": {"mask_type": "continuous"},
    "ewc-mh": {"ewc_lambda": 1e4, "ewc_alpha": 0.75},
}
# The curriculum settings (`run` keywords): 10.24M steps (2000 iterations) per task, one worker,
# evaluation every 200 iterations with 10 episodes of at most 500 steps.
CW10_CURRICULUM = {"steps_per_task": 10_240_000, "num_workers": 1, "eval_interval": 200,
                   "eval_episodes": 10, "eval_max_episode_steps": 500}


def _bound(value: float):
    return None if math.isinf(value) else float(value)


def describe_space(space) -> dict:
    """The C++ description of a Gymnasium (or duck-typed) space: Discrete or Box."""
    if hasattr(space, "n") and tuple(getattr(space, "shape", ()) or ()) == ():
        if int(getattr(space, "start", 0)) != 0:
            raise ValueError(f"Discrete spaces must start at 0, got start={space.start}")
        return {"type": "discrete", "n": int(space.n)}
    if hasattr(space, "low") and hasattr(space, "high") and hasattr(space, "shape"):
        shape = [int(d) for d in space.shape]
        dtype = "uint8" if np.dtype(space.dtype) == np.uint8 else "float32"
        low = np.broadcast_to(np.asarray(space.low, dtype=np.float64), shape).ravel()
        high = np.broadcast_to(np.asarray(space.high, dtype=np.float64), shape).ravel()
        return {"type": "box", "shape": shape, "dtype": dtype,
                "low": [_bound(v) for v in low], "high": [_bound(v) for v in high]}
    raise TypeError(f"unsupported space {space!r}: neuromod learners take Discrete or Box spaces")


class _TaskAdapter:
    """What the C++ 'python' environment talks to: one user environment, normalised."""

    def __init__(self, factory: Callable[[], Any], name: str):
        self.env = factory()
        self.name = name
        obs_space = self.env.observation_space
        self._obs_description = describe_space(obs_space)
        if self._obs_description["type"] != "box":
            raise TypeError(f"task '{name}': the observation space must be a Box, got {obs_space!r}")
        self._obs_dtype = np.uint8 if self._obs_description["dtype"] == "uint8" else np.float32
        self._act_description = describe_space(self.env.action_space)
        self._act_shape = tuple(self._act_description.get("shape", ()))
        spec = getattr(self.env, "spec", None)
        limit = getattr(spec, "max_episode_steps", None) if spec is not None else None
        self._max_steps = int(limit) if isinstance(limit, (int, np.integer)) else None
        if hasattr(self.env, "get_state") and hasattr(self.env, "set_state"):
            self.get_state = self.env.get_state
            self.set_state = self.env.set_state

    def describe(self) -> dict:
        return {"observation_space": self._obs_description, "action_space": self._act_description,
                "max_episode_steps": self._max_steps}

    def _obs(self, obs) -> np.ndarray:
        return np.ascontiguousarray(obs, dtype=self._obs_dtype)

    def reset(self, seed):
        out = self.env.reset(seed=seed) if seed is not None else self.env.reset()
        if isinstance(out, tuple) and len(out) == 2 and isinstance(out[1], dict):
            out = out[0]
        return self._obs(out)

    def step(self, action):
        if self._act_shape:
            action = action.reshape(self._act_shape)
        out = self.env.step(action)
        if len(out) == 5:
            obs, reward, terminated, truncated, _ = out
        elif len(out) == 4:  # Gym < 0.26: done, with TimeLimit's truncation flag in info
            obs, reward, done, info = out
            truncated = bool(info.get("TimeLimit.truncated", False))
            terminated = bool(done) and not truncated
        else:
            raise ValueError(f"task '{self.name}': step() returned {len(out)} values; "
                             "expected (obs, reward, terminated, truncated, info)")
        return self._obs(obs), float(reward), bool(terminated), bool(truncated)


def _task_names(tasks: Sequence, names: Sequence[str] | None) -> list[str]:
    if names is None:
        names = [f"task{i}" for i in range(len(tasks))]
    names = [str(n) for n in names]
    if len(names) != len(tasks):
        raise ValueError(f"task_names has {len(names)} names for {len(tasks)} tasks")
    if len(set(names)) != len(names):
        raise ValueError(f"task names must be unique, got {names}")
    return names


def _deep_merge(base: dict, overlay: dict) -> dict:
    out = dict(base)
    for k, v in overlay.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


class _Registered:
    """Registers the Python tasks with the C++ 'python' environment for a `with` block."""

    def __init__(self, tasks: Sequence[Callable[[], Any]], names: list[str]):
        for i, t in enumerate(tasks):
            if not callable(t):
                raise TypeError(f"tasks[{i}] must be a callable returning an environment "
                                f"(e.g. lambda: MyEnv(...)), got {type(t).__name__}")
        self.table = {n: (lambda t=t, n=n: _TaskAdapter(t, n)) for n, t in zip(names, tasks)}

    def __enter__(self):
        _neuromod._set_python_tasks(self.table)
        return self

    def __exit__(self, *exc):
        _neuromod._set_python_tasks({})


def run(tasks: Sequence[Callable[[], Any]], method: str | Iterable[str] = "mask-blc", *,
        steps_per_task: int, out, seeds: int | None = None, seed: int | None = None,
        task_names: Sequence[str] | None = None, labels: Sequence[int] | None = None,
        label_dim: int | None = None, num_workers: int = 4, eval_interval: int = 10,
        eval_episodes: int = 10, eval_max_episode_steps: int = 1000,
        checkpoint_interval: int = 0, agent: dict | None = None,
        observation_scale: float | None = None,
        method_overrides: dict | None = None, name: str = "python-curriculum",
        threads: int | None = 1, resume: bool = False, force: bool = False,
        quiet: bool = True, with_report: bool = True, progress=None) -> dict:
    """Runs a curriculum of Python tasks with neuromod's C++ methods (ppo, ewc-mh, mask-blc, ...).

    `tasks`: factories, one per task, in curriculum order. Labels default to the task index and
    `label_dim` to the number of tasks (the one-hot task label the methods use). `agent` and
    `method_overrides` are the curriculum's method config sections (e.g.
    `agent={"ppo": {"learning_rate": 1e-3}}`). `observation_scale` multiplies observations
    before the network: by default 1/255 for uint8 observations (the methods' default, made for
    images) and 1.0 for float observations. Everything else is as `neuromod.run`; the
    resolved experiment is written to `out/experiment.yaml` (output and `progress` as
    `neuromod.run`: nothing printed from C++). `threads` > 1 runs seeds side by
    side, but Python environments step one at a time (the GIL).
    """
    tasks = list(tasks)
    if not tasks:
        raise ValueError("tasks must hold at least one environment factory")
    names = _task_names(tasks, task_names)
    labels = list(range(len(tasks))) if labels is None else [int(x) for x in labels]
    if len(labels) != len(tasks):
        raise ValueError(f"labels has {len(labels)} entries for {len(tasks)} tasks")
    methods = [method] if isinstance(method, str) else list(method)
    probe = _TaskAdapter(tasks[0], names[0])
    if observation_scale is None:
        observation_scale = 1 / 255 if probe.describe()["observation_space"]["dtype"] == "uint8" else 1.0
    del probe
    agent = _deep_merge({"ppo": {"observation_scale": float(observation_scale)}}, agent or {})
    tree = {
        "experiment": name,
        "kind": "curriculum",
        "summary": f"{len(tasks)} Python tasks",
        "methods": methods,
        "label_dim": len(tasks) if label_dim is None else int(label_dim),
        "steps_per_task": int(steps_per_task),
        "num_workers": int(num_workers),
        "eval_interval": int(eval_interval),
        "eval_episodes": int(eval_episodes),
        "eval_max_episode_steps": int(eval_max_episode_steps),
        "checkpoint_interval": int(checkpoint_interval),
        "analysis_task": -1,
        "tasks": [{"name": n, "env": "python", "config": {"factory": n}, "label": lab}
                  for n, lab in zip(names, labels)],
        "agent": agent,
        "method_overrides": method_overrides or {},
    }
    with _Registered(tasks, names), tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, f"{name}.yaml")
        with open(path, "w", encoding="utf-8") as f:
            json.dump(tree, f)  # JSON is YAML
        return _runs.run(path, seeds=seeds, seed=seed, out=out, threads=threads, resume=resume,
                         force=force, quiet=quiet, with_report=with_report, progress=progress)


def load_agent(run_dir, tasks: Sequence[Callable[[], Any]],
               task_names: Sequence[str] | None = None) -> "_runs.Agent":
    """Reloads the agent of a Python-task curriculum run (DIR/<method>/seed<k>); `tasks` are the
    run's factories (its spaces are read from the first task)."""
    tasks = list(tasks)
    with _Registered(tasks, _task_names(tasks, task_names)):
        return _runs.Agent(run_dir)
