"""Stand-ins for gym.spaces.Box, Discrete and Tuple (shape bookkeeping; Box broadcasts scalar
bounds to its shape as gym does, which rlkit's NormalizedBoxEnv scales actions with)."""
import numpy as np


class Box(object):
    def __init__(self, low, high, shape=None, dtype=np.float32):
        if shape is None:
            shape = np.shape(low)
        self.shape, self.dtype = tuple(shape), dtype
        self.low = np.broadcast_to(np.asarray(low, dtype=dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=dtype), self.shape).copy()


class Discrete(object):
    def __init__(self, n):
        self.n = n


class Tuple(object):
    def __init__(self, spaces):
        self.spaces = tuple(spaces)
