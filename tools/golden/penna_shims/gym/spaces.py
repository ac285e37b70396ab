"""Stand-ins for gym.spaces.Discrete and gym.spaces.Box (shape bookkeeping only)."""


class Discrete(object):
    def __init__(self, n):
        self.n = n


class Box(object):
    def __init__(self, low, high, shape=None, dtype=None):
        self.low, self.high, self.shape = low, high, tuple(shape)
