"""Stand-in for gym: gym.spaces (see spaces.py) and the gym.Env base class rlkit's environments
derive from (pearl_reference_run.py runs the point robot's)."""
from . import spaces  # noqa: F401


class Env(object):
    """The base class only: rlkit's environments define reset/step themselves."""
    metadata = {}
    reward_range = (-float("inf"), float("inf"))
    spec = None

    def seed(self, seed=None):
        return [seed]

    def close(self):
        pass

    @property
    def unwrapped(self):
        return self
