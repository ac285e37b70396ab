"""Gymnasium registration: `neuromod.gym.register_all()` makes every neuromod environment
available as `gymnasium.make("neuromod/<name>-v0", **flags)` and
`gymnasium.make_vec("neuromod/<name>-v0", num_envs, **flags)` (the C++ `neuromod.VectorEnv` by
default; `vectorization_mode="sync"`/`"async"` wraps single environments instead).

Import-guarded: without the `gymnasium` package, `register_all()` raises ImportError with a
clear message and everything else in neuromod works the same, with duck-typed spaces.
"""

from __future__ import annotations

from .env import _Maker, _VectorMaker, env_id, environment_names

__all__ = ["register_all", "gymnasium_available", "env_id"]


def gymnasium_available() -> bool:
    """Whether the gymnasium package can be imported."""
    try:
        import gymnasium  # noqa: F401, PLC0415
    except ImportError:
        return False
    return True


def register_all() -> list[str]:
    """Registers every neuromod environment with Gymnasium; returns the ids registered."""
    try:
        import gymnasium  # noqa: PLC0415
    except ImportError as e:
        raise ImportError("neuromod.gym.register_all() needs the gymnasium package "
                          "(pip install gymnasium); neuromod.make works without it") from e
    ids = []
    for name in environment_names():
        if name == "python":  # the adapter for Python environments is not a Gymnasium env
            continue
        gid = env_id(name)
        if gid not in gymnasium.registry:
            # No max_episode_steps: the C++ environments truncate themselves.
            gymnasium.register(id=gid, entry_point=_Maker(name),
                               vector_entry_point=_VectorMaker(name))
        ids.append(gid)
    return ids
