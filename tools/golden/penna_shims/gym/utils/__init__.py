"""Stand-in for gym.utils."""
from . import seeding  # noqa: F401
