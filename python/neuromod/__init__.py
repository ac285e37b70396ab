"""neuromod from Python: the C++ environments with Gymnasium semantics, experiment runs, reports
and trained agents, and neuromod's C++ learners on Python environments (`neuromod.lifelong`).

    import neuromod
    env = neuromod.make("ctgraph", depth=2, branching=2, goal=1)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(1)

See docs/python.md for the whole API.
"""

from . import _neuromod
from ._neuromod import ResetNeeded
from .env import Env, EnvSpec, VectorEnv, environment_info, environment_names, make
from .runs import Agent, experiment_names, load_agent, method_names, report, run
from .spaces import Box, Discrete

__version__ = _neuromod.__version__
ResetNeeded.__module__ = "neuromod"  # shown as neuromod.ResetNeeded in tracebacks

__all__ = [
    "Agent", "Box", "Discrete", "Env", "EnvSpec", "ResetNeeded", "VectorEnv", "environment_info",
    "environment_names", "experiment_names", "load_agent", "make", "method_names", "report", "run",
]
