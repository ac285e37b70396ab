"""Stand-in for gym: only gym.spaces is provided (see spaces.py)."""
from . import spaces  # noqa: F401
