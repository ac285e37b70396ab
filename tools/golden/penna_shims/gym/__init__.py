"""Minimal stand-in for the parts of OpenAI gym that dlpbc/penn-a's CT-graph imports
(gym.Env, gym.spaces, gym.make, gym.envs.registration.register). Shim only: no upstream code."""
from . import spaces, utils, error  # noqa: F401
from .envs import registration as _registration


class Env(object):
    pass


def make(env_id):
    return _registration.make(env_id)
