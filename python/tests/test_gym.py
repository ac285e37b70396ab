"""The import-guarded Gymnasium path. Gymnasium is not installed here (Debian 12 has no
python3-gymnasium), so this runs neuromod in a subprocess over a minimal stand-in `gymnasium`
package written below (its Env is a Generic base class like Gymnasium's, its spaces record their
arguments): neuromod must subclass gymnasium.Env, build gymnasium spaces and register every
environment. Without gymnasium, register_all raises ImportError."""

import os
import subprocess
import sys
import textwrap

import pytest

import neuromod
import neuromod.gym

FAKE_GYMNASIUM = {
    "__init__.py": """
        from typing import Generic, TypeVar
        from . import spaces
        O, A = TypeVar("O"), TypeVar("A")
        class Env(Generic[O, A]):
            metadata = {}
            def close(self): pass
        registry = {}
        def register(id, entry_point, **kwargs):
            registry[id] = entry_point
        def make(id, **kwargs):
            return registry[id](**kwargs)
    """,
    "spaces.py": """
        import numpy as np
        class Space:
            def __init__(self, **kw):
                self.__dict__.update(kw)
        class Discrete(Space):
            def __init__(self, n):
                super().__init__(n=n, shape=(), dtype=np.dtype(np.int64))
            def contains(self, x):
                return 0 <= int(x) < self.n
        class Box(Space):
            def __init__(self, low, high, shape, dtype):
                super().__init__(low=low, high=high, shape=shape, dtype=np.dtype(dtype))
            def contains(self, x):
                return np.asarray(x).shape == self.shape
        class MultiDiscrete(Space):
            def __init__(self, nvec):
                super().__init__(nvec=nvec)
    """,
}

CHECK = """
import gymnasium, neuromod, neuromod.gym, numpy as np
ids = neuromod.gym.register_all()
assert "neuromod/ctgraph-v0" in ids and not any("python" in i for i in ids), ids
env = gymnasium.make("neuromod/ctgraph-v0", depth=2)
assert isinstance(env, gymnasium.Env) and isinstance(env, neuromod.Env)
assert isinstance(env.observation_space, gymnasium.spaces.Box)
assert isinstance(env.action_space, gymnasium.spaces.Discrete) and env.action_space.n == 3
obs, info = env.reset(seed=0)
assert obs.dtype == np.uint8 and env.observation_space.contains(obs)
env.step(1)
venv = neuromod.VectorEnv("ctgraph", 4)
assert isinstance(venv.action_space, gymnasium.spaces.MultiDiscrete)
print("ok")
"""


def test_gymnasium_path_with_a_stand_in_package(tmp_path):
    package = tmp_path / "gymnasium"
    package.mkdir()
    for name, text in FAKE_GYMNASIUM.items():
        (package / name).write_text(textwrap.dedent(text))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, "-c", CHECK], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_without_gymnasium_register_all_says_what_to_install():
    if neuromod.gym.gymnasium_available():
        pytest.skip("gymnasium is installed")
    with pytest.raises(ImportError, match="needs the gymnasium package"):
        neuromod.gym.register_all()
    assert isinstance(neuromod.make("ctgraph").action_space, neuromod.Discrete)
