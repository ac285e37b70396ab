"""Stand-ins for gym.spaces.Box, Discrete and Tuple (shape bookkeeping only)."""
import numpy as np


class Box(object):
    def __init__(self, low, high, shape=None, dtype=np.float32):
        if shape is None:
            shape = np.shape(low)
        self.low, self.high, self.shape, self.dtype = low, high, tuple(shape), dtype


class Discrete(object):
    def __init__(self, n):
        self.n = n


class Tuple(object):
    def __init__(self, spaces):
        self.spaces = tuple(spaces)
