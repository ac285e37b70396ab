"""Stepping throughput of neuromod's C++ environments from Python (BENCHMARKS.md, "Python").

    PYTHONPATH=build/python python3 python/benchmarks/step_throughput.py [--seconds 2]

Figures, best of 3 repeats, each a loop of `seconds`: one env stepped with `env.step(int)`
(auto-reset by hand as a Gymnasium user does), VectorEnv(64) with fresh arrays (copy=True) and
with views (copy=False), numpy actions in; the baseline is a pure-Python environment of the same
shape stepped by the same loop (gymnasium's CartPole-v1 when gymnasium is importable).
"""

import argparse
import time

import numpy as np

import neuromod


class PythonChain:
    """A pure-Python environment (5-state chain, numpy observations), the baseline loop."""

    def __init__(self):
        self.s = 2
        self.eye = np.eye(5, dtype=np.float32)

    def reset(self, seed=None):
        self.s = 2
        return self.eye[self.s].copy(), {}

    def step(self, a):
        self.s += 1 if a == 1 else -1
        done = self.s in (0, 4)
        return self.eye[self.s].copy(), float(self.s == 4), done, False, {}


def single(env, seconds, n_actions):
    env.reset(seed=0)
    actions = [int(a) for a in np.random.default_rng(0).integers(0, n_actions, 100_000)]
    step, reset = env.step, env.reset
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()
        steps += len(actions)
    return steps / (time.perf_counter() - t0)


def vector(venv, seconds, n_actions):
    venv.reset(seed=0)
    batches = np.random.default_rng(0).integers(0, n_actions, (1000, venv.num_envs))
    step = venv.step
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in batches:
            step(a)
        steps += batches.size
    return steps / (time.perf_counter() - t0)


def best(f, *args):
    return max(f(*args) for _ in range(3))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    s = args.seconds
    rows = []
    for name, flags in (("ctgraph", {}), ("minigrid", {})):
        env = neuromod.make(name, **flags)
        n = env.action_space.n
        rows.append((f"{name} single env.step", best(single, env, s, n)))
        for copy in (True, False):
            venv = neuromod.VectorEnv(name, 64, copy=copy, **flags)
            rows.append((f"{name} VectorEnv x64 copy={copy}", best(vector, venv, s, n)))
        venv = neuromod.VectorEnv(name, 64, copy=False, state_infos=False, **flags)
        rows.append((f"{name} VectorEnv x64 copy=False state_infos=False",
                     best(vector, venv, s, n)))
    rows.append(("pure-Python chain env, same loop", best(single, PythonChain(), s, 2)))
    try:
        import gymnasium  # noqa: PLC0415

        rows.append(("gymnasium CartPole-v1", best(single, gymnasium.make("CartPole-v1"), s, 2)))
    except ImportError:
        pass
    print("| figure | steps/s |\n|---|---|")
    for label, value in rows:
        print(f"| {label} | {value / 1e6:.2f} M |")


if __name__ == "__main__":
    main()
