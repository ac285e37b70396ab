"""neuromod's C++ environments with Gymnasium semantics: `make`, `Env`, `VectorEnv`.

`make(name, config=None, overrides=None, render_mode=None, default_seed=None, **flags)` builds
a registered environment (names as in `neuromod list`): `config` is a mapping or a YAML file (a
path, or a file under the shipped `configs/envs/`), `overrides` sets dotted config keys
(`{"graph_shape.depth": 3}`) and keyword arguments take the CLI's flag names (`depth=3` for
`--depth`, `max_steps=` for `--max-steps`). An unknown flag or key raises ValueError listing the
valid ones. With gymnasium importable, Env and VectorEnv are gymnasium.Env and
gymnasium.vector.VectorEnv and `spec` is gymnasium's EnvSpec (docs/python.md).
"""

from __future__ import annotations

import operator
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _neuromod
from .spaces import from_description

__all__ = ["make", "Env", "VectorEnv", "EnvSpec", "environment_names", "environment_info",
           "env_id"]

try:  # Real Gymnasium base classes, spaces and EnvSpec when the package is installed.
    import gymnasium as _gym
    import gymnasium.envs.registration  # noqa: F401 - gymnasium.envs.registration.EnvSpec
    import gymnasium.vector  # noqa: F401 - gymnasium.vector.VectorEnv

    _EnvBase: tuple = (_gym.Env,)
    _VectorEnvBase: tuple = (_gym.vector.VectorEnv,)
except ImportError:
    _gym = None
    _EnvBase = ()
    _VectorEnvBase = ()

METADATA = {"render_modes": ["rgb_array"], "render_fps": 4}


def env_id(name: str) -> str:
    """The Gymnasium id of neuromod environment `name`."""
    return f"neuromod/{name}-v0"


def _seeded_generator(seed) -> np.random.Generator:
    """Gymnasium's `seeding.np_random(seed)` generator (PCG64 over SeedSequence(seed))."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))


def environment_names() -> list[str]:
    """Every registered environment name."""
    return list(_neuromod.environment_names())


def environment_info(name: str) -> dict:
    """A registered environment's summary, CLI flags, config keys and default config."""
    return _neuromod.environment_info(name)


@dataclass
class EnvSpec:
    """Gymnasium's EnvSpec fields, for when gymnasium is not installed (with it, `Env.spec` is a
    real `gymnasium.envs.registration.EnvSpec`)."""

    id: str
    entry_point: Any = None
    reward_threshold: float | None = None
    nondeterministic: bool = False
    max_episode_steps: int | None = None
    order_enforce: bool = True
    disable_env_checker: bool = False
    kwargs: dict = field(default_factory=dict)
    additional_wrappers: tuple = ()
    vector_entry_point: Any = None

    def make(self, **kwargs):
        """A new environment of this spec (kwargs override the spec's)."""
        return self.entry_point(**{**self.kwargs, **kwargs})


class _Maker:
    """The entry point of `neuromod/<name>-v0`: `make(name, **kwargs)` (picklable; `metadata`
    tells gymnasium.make the render modes)."""

    metadata = METADATA

    def __init__(self, name: str):
        self.name = name

    def __call__(self, **kwargs) -> "Env":
        return make(self.name, **kwargs)

    def __repr__(self) -> str:
        return f"neuromod.make({self.name!r}, ...)"

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and other.name == self.name

    def __hash__(self) -> int:
        return hash((type(self), self.name))


class _VectorMaker(_Maker):
    """The vector entry point of `neuromod/<name>-v0`: `VectorEnv(name, num_envs, **kwargs)`."""

    def __call__(self, num_envs: int = 1, **kwargs) -> "VectorEnv":
        return VectorEnv(self.name, num_envs, **kwargs)

    def __repr__(self) -> str:
        return f"neuromod.VectorEnv({self.name!r}, ...)"


def make_spec(name: str, kwargs: dict) -> Any:
    """The spec of `make(name, **kwargs)`: gymnasium's EnvSpec when importable, else ours."""
    cls = _gym.envs.registration.EnvSpec if _gym is not None else EnvSpec
    return cls(id=env_id(name), entry_point=_Maker(name), vector_entry_point=_VectorMaker(name),
               kwargs=_deep_copy(kwargs))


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

    `reset()` without a seed continues the environment's random stream; the first reset of a
    fresh environment without a seed draws its seed from the OS (Gymnasium's rule) unless the
    environment was made with `default_seed=` (then that seed: deterministic runs). `np_random`
    is Gymnasium's generator for the last seed (`seeding.np_random(seed)`); the C++ environment
    draws from its own generator, seeded with the same seed. `step` before the first reset or
    after `terminated`/`truncated` raises `neuromod.ResetNeeded`. `info["state"]` is the
    environment's name for the state reached (CT-graph: home, wait, decision, end, crash).
    """

    metadata = METADATA

    def __init__(self, name: str, config: dict | None = None, render_mode: str | None = None,
                 default_seed: int | None = None, spec_kwargs: dict | None = None):
        _neuromod._Env.__init__(self, name, config or {}, default_seed)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.observation_space = from_description(self._observation_space)
        self.action_space = from_description(self._action_space)
        self.spec = make_spec(name, spec_kwargs if spec_kwargs is not None else {})
        self.reward_range = (-float("inf"), float("inf"))
        self._closed = False
        self._init_args = (name, _deep_copy(config or {}), render_mode, default_seed,
                           _deep_copy(spec_kwargs or {}))
        self._rng, self._rng_epoch, self._rng_seed = None, 0, None

    @property
    def unwrapped(self) -> "Env":
        return self

    # --- np_random: follows the seed of the last seeded reset (Gymnasium's `_np_random`) ---
    @property
    def _np_random(self):
        epoch = self._seed_epoch
        if self._rng_epoch != epoch:  # reseeded since the generator was made
            self._rng_epoch = epoch
            self._rng_seed = self._seed
            self._rng = _seeded_generator(self._rng_seed)
        return self._rng

    @_np_random.setter
    def _np_random(self, value) -> None:
        self._rng, self._rng_epoch, self._rng_seed = value, self._seed_epoch, -1

    @property
    def np_random(self) -> np.random.Generator:
        """Gymnasium's generator of the last seed (one of fresh entropy before any reset)."""
        if self._np_random is None:
            sequence = np.random.SeedSequence()
            self._rng, self._rng_seed = _seeded_generator(sequence), int(sequence.entropy)
        return self._rng

    @np_random.setter
    def np_random(self, value) -> None:
        self._np_random = value

    @property
    def np_random_seed(self) -> int:
        """The seed of `np_random` (-1 when a generator was assigned directly)."""
        self.np_random  # noqa: B018 - makes one as Gymnasium does when there is none
        return self._rng_seed

    @property
    def _np_random_seed(self):
        return self._rng_seed if self._np_random is not None else None

    def close(self) -> None:
        """Nothing to release (the C++ instance goes with the object); kept for the API."""
        self._closed = True

    # --- pickling (copy.deepcopy, multiprocessing): constructor arguments + get_state ---
    def __reduce__(self):
        rng = (self._np_random, self._rng_epoch, self._rng_seed)
        return (_restore_env,
                (self._init_args, self._pickle_state(), rng, self._closed, self.spec))

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<neuromod.Env {self.name} obs={self.observation_space} act={self.action_space}>"


def _restore_env(init_args, state, rng, closed, spec) -> Env:
    env = Env(*init_args)
    env.spec = spec
    env._restore_pickle_state(state)
    env._rng, env._rng_epoch, env._rng_seed = rng
    env._closed = closed
    return env


def make(name: str, config=None, overrides: dict | None = None, render_mode: str | None = None,
         default_seed: int | None = None, **flags) -> Env:
    """Builds registered environment `name` (see module docstring for config/overrides/flags).

    `default_seed` is the seed of a first `reset()` without one (default: drawn from the OS).
    """
    spec_kwargs = dict(flags)
    if config is not None:
        spec_kwargs["config"] = config
    if overrides:
        spec_kwargs["overrides"] = overrides
    if default_seed is not None:
        spec_kwargs["default_seed"] = default_seed
    return Env(name, resolve_config(name, config, overrides, **flags), render_mode=render_mode,
               default_seed=default_seed, spec_kwargs=spec_kwargs)


_AUTORESET_MODES = {"next_step": "next_step", "NextStep": "next_step",
                    "same_step": "same_step", "SameStep": "same_step"}


def _autoreset_mode(mode):
    """(the metadata value, the C++ name) of an autoreset mode: "next_step"/"same_step", or
    gymnasium.vector.AutoresetMode.NEXT_STEP/SAME_STEP (or their values)."""
    name = _AUTORESET_MODES.get(getattr(mode, "value", mode)) if isinstance(
        getattr(mode, "value", mode), str) else None
    if name is None:
        raise ValueError(f"autoreset_mode must be 'next_step' or 'same_step' "
                         f"(gymnasium.vector.AutoresetMode.NEXT_STEP / SAME_STEP), got {mode!r}")
    if _gym is not None:
        member = "NEXT_STEP" if name == "next_step" else "SAME_STEP"
        return getattr(_gym.vector.AutoresetMode, member), name
    return name, name


# Attributes every copy of a VectorEnv shares (get_attr returns one per copy).
_SHARED_ATTRIBUTES = ("spec", "metadata", "render_mode", "observation_space", "action_space",
                      "max_episode_steps", "config", "name", "reward_range")


class VectorEnv(_neuromod._VectorEnv, *_VectorEnvBase):
    """`num_envs` copies of one environment stepped together in C++, with Gymnasium 1.x's vector
    API (a `gymnasium.vector.VectorEnv` when gymnasium is importable).

    `autoreset_mode`: "next_step" (Gymnasium's default: a copy that ended shows its last
    observation and is reset on the next step, its action ignored) or "same_step" (reset at once;
    the last observation and info in `infos["final_obs"]`/`infos["final_info"]`, masks
    `"_final_obs"`/`"_final_info"`); `metadata["autoreset_mode"]` says which. `reset(seed=s)`
    resets copy i with seed s + i, `reset(seed=[...])` with one seed (or None) per copy,
    `reset()` continues every copy's stream (copies never reset draw an OS seed, or
    `default_seed + i`); `options={"reset_mask": mask}` resets only those copies. `infos["state"]`
    (object array) and `infos["_state"]` hold each copy's info, as SyncVectorEnv merges them.
    `state_infos=False` leaves those out (SyncVectorEnv's infos no longer match; fastest).
    Arrays: obs of the C++ dtype, rewards float64, flags bool; with `copy=False` they are
    read-only views of the C++ buffers, overwritten by the next step (fastest).
    """

    def __init__(self, name: str, num_envs: int, config=None, overrides: dict | None = None,
                 copy: bool = True, autoreset_mode="next_step", render_mode: str | None = None,
                 default_seed: int | None = None, state_infos: bool = True, **flags):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            # (not int(): 2.5 would be truncated to 2 copies)
            raise TypeError(f"num_envs must be an integer, got {num_envs!r}")
        mode, cpp_mode = _autoreset_mode(autoreset_mode)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        resolved = resolve_config(name, config, overrides, **flags)
        _neuromod._VectorEnv.__init__(self, name, int(num_envs), resolved, bool(copy), cpp_mode,
                                      default_seed, bool(state_infos))
        self.name = name
        self.config = _deep_copy(resolved)
        self.metadata = {**METADATA, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.closed = False
        self.single_observation_space = from_description(self._single_observation_space)
        self.single_action_space = from_description(self._single_action_space)
        self.observation_space = from_description(self._single_observation_space, batch=self.num_envs)
        self.action_space = from_description(self._single_action_space, batch=self.num_envs)
        spec_kwargs = dict(flags)
        if config is not None:
            spec_kwargs["config"] = config
        if overrides:
            spec_kwargs["overrides"] = overrides
        self.spec = make_spec(name, spec_kwargs)
        self._init_args = (name, int(num_envs), _deep_copy(config), _deep_copy(overrides),
                           bool(copy), cpp_mode, render_mode, default_seed, bool(state_infos),
                           dict(flags))
        self._np_random, self._np_random_seed = None, None

    def reset(self, *, seed=None, options: dict | None = None):
        """Resets the copies -> (obs, infos); see the class docstring for `seed` and `options`."""
        obs, infos = _neuromod._VectorEnv.reset(self, seed=seed, options=options)
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            self._np_random, self._np_random_seed = _seeded_generator(int(seed)), int(seed)
        return obs, infos

    @property
    def np_random(self) -> np.random.Generator:
        """Gymnasium's generator of the last integer seed (fresh entropy before one)."""
        if self._np_random is None:
            sequence = np.random.SeedSequence()
            self._np_random = _seeded_generator(sequence)
            self._np_random_seed = int(sequence.entropy)
        return self._np_random

    @np_random.setter
    def np_random(self, value) -> None:
        self._np_random, self._np_random_seed = value, -1

    @property
    def np_random_seed(self) -> int:
        self.np_random  # noqa: B018
        return self._np_random_seed

    @property
    def unwrapped(self) -> "VectorEnv":
        return self

    def get_attr(self, name: str) -> tuple:
        """One value per copy of an attribute the copies share (spec, spaces, config, ...)."""
        if name not in _SHARED_ATTRIBUTES:
            raise AttributeError(
                f"VectorEnv.get_attr: '{name}' is not available; the copies live in C++ and share "
                f"these attributes: {', '.join(_SHARED_ATTRIBUTES)} (call('render') and "
                f"call('get_state') give per-copy values)")
        if name == "observation_space":
            value = self.single_observation_space
        elif name == "action_space":
            value = self.single_action_space
        elif name == "max_episode_steps":
            value = self._probe().max_episode_steps
        else:
            value = getattr(self, name)
        return tuple(value for _ in range(self.num_envs))

    def call(self, name: str, *args, **kwargs) -> tuple:
        """Per-copy `render()` or `get_state()`, or get_attr(name) for a shared attribute."""
        if name == "render":
            return _neuromod._VectorEnv.render(self)
        if name == "get_state":
            return tuple(self._pickle_state()["copies"])
        return self.get_attr(name)

    def set_attr(self, name: str, values) -> None:
        """Refused: the copies are C++ objects configured when the VectorEnv is built."""
        raise AttributeError(f"VectorEnv.set_attr('{name}'): the copies are C++ environments; "
                             f"configure them through VectorEnv(name, num_envs, ...) instead")

    def render(self):
        """One (H, W, 3) uint8 picture per copy (render_mode='rgb_array'), else None."""
        if self.render_mode is None:
            return None
        return _neuromod._VectorEnv.render(self)

    def _probe(self) -> Env:
        if "_probe_env" not in self.__dict__:
            self._probe_env = Env(self.name, self.config)
        return self._probe_env

    def close(self, **kwargs) -> None:
        """Nothing to release; marks the VectorEnv closed (Gymnasium's API)."""
        self.closed = True

    def __reduce__(self):
        rng = (self._np_random, self._np_random_seed)
        return (_restore_vector_env,
                (self._init_args, self._pickle_state(), rng, self.closed, self.spec))

    def __repr__(self) -> str:
        return f"<neuromod.VectorEnv {self.name} x{self.num_envs}>"


def _restore_vector_env(init_args, state, rng, closed, spec) -> VectorEnv:
    (name, num_envs, config, overrides, copy, mode, render_mode, default_seed, state_infos,
     flags) = init_args
    venv = VectorEnv(name, num_envs, config, overrides, copy, mode, render_mode, default_seed,
                     state_infos, **flags)
    venv._restore_pickle_state(state)
    venv._np_random, venv._np_random_seed = rng
    venv.closed = closed
    venv.spec = spec
    return venv
