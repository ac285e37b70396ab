"""Observation and action spaces with Gymnasium's interface, for when gymnasium is not installed.

`Discrete(n)` and `Box(low, high, shape, dtype)` have the attributes and methods RL code reads
(`n`, `shape`, `dtype`, `low`, `high`, `sample()`, `contains()`, `seed()`). When the `gymnasium`
package is importable, `from_description` builds real `gymnasium.spaces` objects instead.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Discrete", "Box", "from_description"]


class Discrete:
    """The integers 0..n-1 (Gymnasium's Discrete with start=0)."""

    def __init__(self, n: int, seed: int | None = None):
        if int(n) < 1:
            raise ValueError(f"Discrete: n must be positive, got {n}")
        self.n = int(n)
        self.start = 0
        self.shape: tuple[int, ...] = ()
        self.dtype = np.dtype(np.int64)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed: int | None = None) -> list[int | None]:
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self) -> np.int64:
        return np.int64(self._rng.integers(self.n))

    def contains(self, x) -> bool:
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, (int, np.integer)):
            return 0 <= int(x) < self.n
        if isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
            return 0 <= int(x) < self.n
        return False

    __contains__ = contains

    def __repr__(self) -> str:
        return f"Discrete({self.n})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Discrete) and other.n == self.n


class Box:
    """Arrays of `shape` and `dtype` with per-element bounds low <= x <= high (±inf allowed)."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed: int | None = None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) > 0 else np.shape(high)
        self.shape = tuple(int(d) for d in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self._rng = np.random.default_rng(seed)

    def seed(self, seed: int | None = None) -> list[int | None]:
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self) -> np.ndarray:
        """Uniform inside finite bounds; normal / shifted exponential where a side is unbounded."""
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        if self.dtype.kind in "iu":
            return self._rng.integers(low, high + 1, size=self.shape).astype(self.dtype)
        out = np.empty(self.shape)
        bounded = np.isfinite(low) & np.isfinite(high)
        lower_only = np.isfinite(low) & ~np.isfinite(high)
        upper_only = ~np.isfinite(low) & np.isfinite(high)
        free = ~np.isfinite(low) & ~np.isfinite(high)
        out[bounded] = self._rng.uniform(low[bounded], high[bounded])
        out[lower_only] = low[lower_only] + self._rng.exponential(size=lower_only.sum())
        out[upper_only] = high[upper_only] - self._rng.exponential(size=upper_only.sum())
        out[free] = self._rng.normal(size=free.sum())
        return out.astype(self.dtype)

    def contains(self, x) -> bool:
        try:
            a = np.asarray(x)
        except Exception:  # noqa: BLE001 - anything numpy cannot read is not a member
            return False
        if a.shape != self.shape or not np.can_cast(a.dtype, self.dtype):
            return False
        return bool(np.all(a >= self.low) and np.all(a <= self.high))

    __contains__ = contains

    def __repr__(self) -> str:
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other) -> bool:
        return (isinstance(other, Box) and other.shape == self.shape and other.dtype == self.dtype
                and np.array_equal(other.low, self.low) and np.array_equal(other.high, self.high))


def _bounds(value, shape, infinity: float):
    """A bound from the C++ description: one number or a list; None stands for ±infinity."""
    if isinstance(value, list):
        flat = [infinity if v is None else v for v in value]
        return np.asarray(flat, dtype=np.float64).reshape(shape)
    return infinity if value is None else value


def from_description(description: dict, batch: int | None = None):
    """The space a C++ description (`Space::ToJson`) names, gymnasium's when importable.

    With `batch`, the space of `batch` stacked copies (a VectorEnv's batched space).
    """
    try:
        import gymnasium.spaces as gs  # noqa: PLC0415 - optional dependency
    except ImportError:
        gs = None
    if description["type"] == "discrete":
        n = description["n"]
        if batch is not None:
            return Box(0, n - 1, (batch,), np.int64) if gs is None else gs.MultiDiscrete([n] * batch)
        return Discrete(n) if gs is None else gs.Discrete(n)
    shape = tuple(description["shape"])
    dtype = np.dtype(description["dtype"])
    low = _bounds(description["low"], shape, -np.inf)
    high = _bounds(description["high"], shape, np.inf)
    if batch is not None:
        shape = (batch,) + shape
        low = np.broadcast_to(low, shape)
        high = np.broadcast_to(high, shape)
    if dtype == np.uint8:
        low = np.asarray(low).astype(np.uint8) if np.ndim(low) else int(low)
        high = np.asarray(high).astype(np.uint8) if np.ndim(high) else int(high)
    elif np.ndim(low) or np.ndim(high):  # bounds in the space's dtype (gymnasium warns otherwise)
        low = np.broadcast_to(np.asarray(low, dtype=dtype), shape)
        high = np.broadcast_to(np.asarray(high, dtype=dtype), shape)
    cls = Box if gs is None else gs.Box
    return cls(low=low, high=high, shape=shape, dtype=dtype)
