"""gym.envs.registration.register / make: 'module:Class' entry points, instantiated on make."""
import importlib

_REGISTRY = {}


def register(id, entry_point):
    _REGISTRY[id] = entry_point


def make(env_id):
    module, name = _REGISTRY[env_id].split(":")
    return getattr(importlib.import_module(module), name)()
