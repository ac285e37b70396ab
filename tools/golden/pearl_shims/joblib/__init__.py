"""Stand-in for joblib (imported by rlkit/core/logger.py; snapshots are never written here)."""


def dump(*args, **kwargs):
    raise NotImplementedError("joblib stand-in: snapshots are not written by the generator")


def load(*args, **kwargs):
    raise NotImplementedError("joblib stand-in: snapshots are not read by the generator")
