#!/usr/bin/env python3
"""PEARL meta-training on the point robot with the authors' own code, for an A/B against
`neuromod run pearl-point-robot-small` (issue 22 §2: does the reference learn at the reduced sizes
where ours has not yet been seen to?).

The reference is dlpbc/nm-metarl e90252a, `nm_oyster/` (katerakelly/oyster's rlkit with the NM
policy). This script imports its modules from a checkout and builds the networks as
`launch_experiment.py`'s `experiment()` does, except for the widths (policy/Q/V `--net-size`, the
encoder `--encoder-size`: launch_experiment.py hard-codes the encoder's [200]*3), with the
algorithm options of `configs/default.py` updated by `configs/point-robot-v0.json` (the preset of
`pearl-point-robot`). The iteration loop is `MetaRLAlgorithm.train()`'s, written out so that the
logger and gtimer are not needed: the same calls (`collect_data`, `_do_training`) in the same
order on the same random streams; after each iteration `_do_eval(eval_tasks)` — the method behind
oyster's "AverageReturn_all_test_tasks" — gives the test return (the training-task evaluation
and the snapshots are skipped). It contains no copy of their code. Compatibility: numpy 1.24's
removed aliases np.bool/np.int/np.float are restored as the builtins. Import stand-ins:
tools/golden/pearl_shims (gym.Env and gym.spaces, gtimer, joblib, mujoco_py), and a stand-in for
the package `rlkit.envs` that registers only the point robot's module (its `__init__` imports
every environment, the MuJoCo ones too).

Writes OUT/progress.csv (iteration, env_steps, train_steps, test_return, seconds) after every
iteration. One intra-op thread, so the two cores can run two things.

Run (Debian's python3-torch 1.13, numpy 1.24):
  git clone https://github.com/dlpbc/nm-metarl && git -C nm-metarl checkout e90252a
  /usr/bin/python3 tools/golden/pearl_reference_run.py --nm-metarl nm-metarl --out OUT \
      --iterations 100 --net-size 64 --encoder-size 64 [--nm --nm-size 4] [--seed 0]
"""
import argparse
import csv
import json
import os
import sys
import time
import types

HERE = os.path.dirname(os.path.abspath(__file__))


def import_reference(nm_metarl):
    root = os.path.join(nm_metarl, "nm_oyster")
    sys.path[:0] = [os.path.join(HERE, "pearl_shims"), root]
    os.chdir(root)  # configs/ and rlkit/ are imported relative to it
    import rlkit  # noqa: F401
    envs = types.ModuleType("rlkit.envs")
    envs.__path__ = [os.path.join(root, "rlkit", "envs")]
    envs.ENVS = {}

    def register_env(name):
        def register(fn):
            envs.ENVS[name] = fn
            return fn
        return register

    envs.register_env = register_env
    sys.modules["rlkit.envs"] = envs
    rlkit.envs = envs
    import rlkit.envs.point_robot  # noqa: F401  (registers point-robot-v0)
    return envs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nm-metarl", required=True, help="checkout of dlpbc/nm-metarl at e90252a")
    ap.add_argument("--out", required=True)
    ap.add_argument("--iterations", type=int, default=100)
    ap.add_argument("--net-size", type=int, default=300)
    ap.add_argument("--encoder-size", type=int, default=200)
    ap.add_argument("--nm", action="store_true", help="the NM actor (NMTanhGaussianPolicy)")
    ap.add_argument("--nm-size", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--train-steps", type=int, help="gradient steps per iteration (preset 1000)")
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    envs = import_reference(os.path.abspath(args.nm_metarl))

    import numpy as np
    import torch
    # The reference was written for numpy < 1.24, which still had these aliases of the builtins.
    for name, alias in (("bool", bool), ("int", int), ("float", float)):
        if not hasattr(np, name):
            setattr(np, name, alias)
    torch.set_num_threads(1)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    from configs.default import default_config
    from rlkit.envs.wrappers import NormalizedBoxEnv
    from rlkit.torch.networks import FlattenMlp, MlpEncoder
    from rlkit.torch.sac.agent import PEARLAgent
    from rlkit.torch.sac.policies import NMTanhGaussianPolicy, TanhGaussianPolicy
    from rlkit.torch.sac.sac import PEARLSoftActorCritic
    import rlkit.torch.pytorch_util as ptu

    variant = default_config
    with open("configs/point-robot-v0.json") as f:
        preset = json.load(f)
    for key, value in preset.items():
        if isinstance(value, dict):
            variant[key].update(value)
        else:
            variant[key] = value
    algo = dict(variant["algo_params"])
    algo["num_iterations"] = args.iterations
    if args.train_steps is not None:
        algo["num_train_steps_per_itr"] = args.train_steps
    env = NormalizedBoxEnv(envs.ENVS[variant["env_name"]](**variant["env_params"]))
    tasks = env.get_all_task_idx()
    obs_dim = int(np.prod(env.observation_space.shape))
    action_dim = int(np.prod(env.action_space.shape))
    latent = variant["latent_size"]
    n, e = args.net_size, args.encoder_size
    encoder = MlpEncoder(hidden_sizes=[e, e, e], input_size=obs_dim + action_dim + 1,
                         output_size=2 * latent)
    qf1 = FlattenMlp(hidden_sizes=[n, n, n], input_size=obs_dim + action_dim + latent,
                     output_size=1)
    qf2 = FlattenMlp(hidden_sizes=[n, n, n], input_size=obs_dim + action_dim + latent,
                     output_size=1)
    vf = FlattenMlp(hidden_sizes=[n, n, n], input_size=obs_dim + latent, output_size=1)
    if args.nm:
        policy = NMTanhGaussianPolicy(hidden_sizes=[n, n, n], obs_dim=obs_dim + latent,
                                      latent_dim=latent, action_dim=action_dim,
                                      nm_dim=args.nm_size)
    else:
        policy = TanhGaussianPolicy(hidden_sizes=[n, n, n], obs_dim=obs_dim + latent,
                                    latent_dim=latent, action_dim=action_dim)
    agent = PEARLAgent(latent, encoder, policy, **algo)
    a = PEARLSoftActorCritic(env=env, train_tasks=list(tasks[:variant["n_train_tasks"]]),
                             eval_tasks=list(tasks[-variant["n_eval_tasks"]:]),
                             nets=[agent, qf1, qf2, vf], latent_dim=latent, **algo)
    ptu.set_gpu_mode(False)
    goals = [list(map(float, g)) for g in env.wrapped_env.goals] if hasattr(
        env, "wrapped_env") else None
    with open(os.path.join(out, "config.json"), "w") as f:
        json.dump({"args": vars(args), "algo_params": algo, "env_name": variant["env_name"],
                   "goals": goals}, f, indent=1)

    from rlkit.data_management.path_builder import PathBuilder
    a._current_path_builder = PathBuilder()
    path = os.path.join(out, "progress.csv")
    with open(path, "w", newline="") as f:
        csv.writer(f).writerow(["iteration", "env_steps", "train_steps", "test_return",
                                "seconds"])
    start = time.time()
    for it in range(a.num_iterations):  # MetaRLAlgorithm.train(), without logger and gtimer
        a._start_epoch(it)
        a.training_mode(True)
        if it == 0:
            for idx in a.train_tasks:
                a.task_idx = idx
                a.env.reset_task(idx)
                a.collect_data(a.num_initial_steps, 1, np.inf)
        for _ in range(a.num_tasks_sample):
            idx = np.random.randint(len(a.train_tasks))
            a.task_idx = idx
            a.env.reset_task(idx)
            a.enc_replay_buffer.task_buffers[idx].clear()
            if a.num_steps_prior > 0:
                a.collect_data(a.num_steps_prior, 1, np.inf)
            if a.num_steps_posterior > 0:
                a.collect_data(a.num_steps_posterior, 1, a.update_post_train)
            if a.num_extra_rl_steps_posterior > 0:
                a.collect_data(a.num_extra_rl_steps_posterior, 1, a.update_post_train,
                               add_to_enc_buffer=False)
        for _ in range(a.num_train_steps_per_itr):
            indices = np.random.choice(a.train_tasks, a.meta_batch)
            a._do_training(indices)
            a._n_train_steps_total += 1
        a.training_mode(False)
        final_returns, _ = a._do_eval(a.eval_tasks, it)
        with open(path, "a", newline="") as f:
            csv.writer(f).writerow([it, a._n_env_steps_total, a._n_train_steps_total,
                                    float(np.mean(final_returns)), time.time() - start])
        print(f"iteration {it}: test return {np.mean(final_returns):.2f} "
              f"({time.time() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    sys.exit(main())
