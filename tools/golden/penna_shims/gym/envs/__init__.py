"""Stand-in for gym.envs."""
from . import registration  # noqa: F401
