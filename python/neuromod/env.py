"""neuromod's C++ environments with Gymnasium semantics: `make`, `Env`, `VectorEnv`.

`make(name, config=None, overrides=None, **flags)` builds a registered environment (names as in
`neuromod list`): `config` is a mapping or a YAML file (a path, or a file under the shipped
`configs/envs/`), `overrides` sets dotted config keys (`{"graph_shape.depth": 3}`) and keyword
arguments take the CLI's flag names (`depth=3` for `--depth`, `max_steps=` for `--max-steps`).
An unknown flag or key raises ValueError listing the valid ones.
"""

from __future__ import annotations

import operator
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _neuromod
from .spaces import from_description

__all__ = ["make", "Env", "VectorEnv", "EnvSpec", "environment_names", "environment_info"]

try:  # Real Gymnasium base class and spaces when the package is installed.
    import gymnasium as _gym  # noqa: F401

    _EnvBase: tuple = (_gym.Env,)
except ImportError:
    _gym = None
    _EnvBase = ()


def environment_names() -> list[str]:
    """Every registered environment name."""
    return list(_neuromod.environment_names())


def environment_info(name: str) -> dict:
    """A registered environment's summary, CLI flags, config keys and default config."""
    return _neuromod.environment_info(name)


@dataclass
class EnvSpec:
    """Gymnasium-like metadata: id, the resolved config, the time limit."""

    id: str
    config: dict = field(default_factory=dict)
    max_episode_steps: int | None = None
    kwargs: dict = field(default_factory=dict)
    entry_point: str = "neuromod:make"


def _set_dotted(tree: dict, key: str, value: Any) -> None:
    parts = key.split(".")
    node = tree
    for p in parts[:-1]:
        child = node.get(p)
        if not isinstance(child, dict):
            child = {}
            node[p] = child
        node = child
    node[parts[-1]] = value


def _load_config(config) -> dict:
    if config is None:
        return {}
    if isinstance(config, dict):
        return _deep_copy(config)
    if isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
        if not os.path.exists(path):
            shipped = os.path.join(_neuromod.config_root(), "envs", path)
            if not os.path.exists(shipped):
                raise ValueError(f"config file '{path}' does not exist (nor under {shipped})")
            path = shipped
        tree = _neuromod.load_yaml(path)
        if tree is None:
            return {}
        if not isinstance(tree, dict):
            raise ValueError(f"config file '{path}' holds a {type(tree).__name__}; expected a "
                             "mapping of config keys")
        return tree
    raise TypeError(f"config must be a dict, a YAML file path or None, got {type(config).__name__}")


def _deep_copy(tree):
    if isinstance(tree, dict):
        return {k: _deep_copy(v) for k, v in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [_deep_copy(v) for v in tree]
    return tree


def resolve_config(name: str, config=None, overrides: dict | None = None, **flags) -> dict:
    """The config tree `make` would pass to the C++ factory (before defaults are filled in)."""
    info = _neuromod.environment_info(name)
    tree = _load_config(config)
    by_flag = {o["flag"].lstrip("-").replace("-", "_"): o["key"] for o in info["cli_options"]}
    for k, v in flags.items():
        if k not in by_flag:
            valid = ", ".join(sorted(by_flag)) or "none"
            raise ValueError(
                f"make('{name}'): unknown option '{k}'; its options (CLI flags) are: {valid}; "
                f"set any config key with overrides={{'key.path': value}} "
                f"(keys: {', '.join(info['config_keys'])})")
        _set_dotted(tree, by_flag[k], v)
    for k, v in (overrides or {}).items():
        if k not in info["config_keys"] and not any(c.startswith(k + ".") for c in info["config_keys"]):
            raise ValueError(f"make('{name}'): unknown config key '{k}'; valid keys: "
                             f"{', '.join(info['config_keys'])}")
        _set_dotted(tree, k, v)
    return tree


class Env(_neuromod._Env, *_EnvBase):
    """One C++ environment: `reset(seed=None, options=None) -> (obs, info)`,
    `step(action) -> (obs, reward, terminated, truncated, info)`, spaces, `render()`, `close()`.

    `reset()` without a seed continues the environment's random stream (a fresh environment's
    stream is seed 0). `step` before the first reset or after `terminated`/`truncated` raises
    `neuromod.ResetNeeded`. `info["state"]` is the environment's name for the state reached
    (CT-graph: home, wait, decision, end, crash).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, name: str, config: dict | None = None, render_mode: str | None = None):
        _neuromod._Env.__init__(self, name, config or {})
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.observation_space = from_description(self._observation_space)
        self.action_space = from_description(self._action_space)
        self.spec = EnvSpec(id=name, config=self.config, max_episode_steps=self.max_episode_steps)
        self.reward_range = (-float("inf"), float("inf"))
        self._closed = False

    @property
    def unwrapped(self) -> "Env":
        return self

    @property
    def np_random(self):  # Gymnasium API; neuromod environments own their C++ generator
        return None

    def close(self) -> None:
        """Nothing to release (the C++ instance goes with the object); kept for the API."""
        self._closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<neuromod.Env {self.name} obs={self.observation_space} act={self.action_space}>"


def make(name: str, config=None, overrides: dict | None = None, render_mode: str | None = None,
         **flags) -> Env:
    """Builds registered environment `name` (see module docstring for config/overrides/flags)."""
    return Env(name, resolve_config(name, config, overrides, **flags), render_mode=render_mode)


class VectorEnv(_neuromod._VectorEnv):
    """`num_envs` copies of one environment stepped together in C++ (same-step auto-reset).

    `reset(seed=None) -> (obs, infos)` resets copy i with seed DeriveSeed(seed, i);
    `step(actions) -> (obs, rewards, terminated, truncated, infos)` with batched numpy arrays
    (obs of the C++ dtype, rewards float64, flags bool). When copies end an episode, infos holds
    `final_observation`, `_final_observation` (mask), `episode_return`, `episode_length`.
    With `copy=False` the arrays are read-only views of the C++ buffers, overwritten by the next
    step (fastest); by default each array is one fresh copy of the batch.
    """

    def __init__(self, name: str, num_envs: int, config=None, overrides: dict | None = None,
                 copy: bool = True, **flags):
        # operator.index: 2.5 is refused (int() would truncate it to 2 copies).
        _neuromod._VectorEnv.__init__(self, name, operator.index(num_envs),
                                      resolve_config(name, config, overrides, **flags), copy)
        self.name = name
        self.single_observation_space = from_description(self._single_observation_space)
        self.single_action_space = from_description(self._single_action_space)
        self.observation_space = from_description(self._single_observation_space, batch=self.num_envs)
        self.action_space = from_description(self._single_action_space, batch=self.num_envs)

    def close(self) -> None:
        """Nothing to release; kept for the Gymnasium API."""

    def __repr__(self) -> str:
        return f"<neuromod.VectorEnv {self.name} x{self.num_envs}>"

