#!/usr/bin/env python3
"""One PEARL gradient step computed by the authors' own code, for pearl_golden_test.cc.

The reference is dlpbc/nm-metarl e90252a, `nm_oyster/` (rlkit; the learner is katerakelly/oyster
44e20fd's): `rlkit/torch/sac/sac.py` (PEARLSoftActorCritic: _do_training, _take_step, _min_q,
_update_target_network), `rlkit/torch/sac/agent.py` (PEARLAgent: clear_z, infer_posterior,
sample_z, compute_kl_div, forward), `rlkit/torch/sac/policies.py` (TanhGaussianPolicy,
NMTanhGaussianPolicy), `rlkit/torch/networks.py` (Mlp, FlattenMlp, MlpEncoder, NMMlp),
`rlkit/torch/nmlinear.py`, `rlkit/torch/distributions.py` (TanhNormal) and
`rlkit/torch/pytorch_util.py`. This script imports those modules from a checkout, builds the
networks as `launch_experiment.py` does (at small sizes), and calls `_do_training` on a fixed
batch; it contains no copy of them. What it adds:

* import stand-ins (tools/golden/pearl_shims: gtimer, joblib, gym.spaces) for packages the
  modules import but this code path does not use;
* `sample_sac` and `sample_context` of the algorithm object return the fixed RL batch and context
  batch (instead of drawing from the replay buffers), in the layout they return: [T, B, ·] and
  [T, N, obs + act + 1];
* the standard-normal draws are fixed: `torch.distributions.Normal.rsample` / `.sample` are
  replaced by loc + scale·ε with ε taken from a list, in call order. `_do_training` draws
  T times in `clear_z` (prior; discarded), T times in `infer_posterior`'s `sample_z` (discarded:
  `agent.forward` samples again), T times in `forward`'s `sample_z` (the z the step uses) and
  once in `TanhNormal.rsample` ([T·B, act]: the policy's reparameterised actions). The
  discarded draws get their own values, so the fixture also shows that they do not matter;
* forward hooks and wrapped optimiser `step`s record what the step computed: the posterior
  (agent.z_means, z_vars), z, the Q/V/V̄ predictions, the policy's outputs, each optimiser's
  gradients at its step (Adam's state after its first step holds them too: exp_avg = 0.1 g),
  every network's parameters after the step and the target V after the soft update.

Initial parameters: the networks are built by their constructors (rlkit's fanin init, biases
0.1, last layers U(±init_w)), then every parameter is overwritten with numpy
RandomState(seed) draws (weights U(±sqrt(6/(fan_in + fan_out))), biases U(±0.3)) so that every
path carries signal (rlkit's 3e-3 output layers would make the Q values ~0). The target V is
drawn separately (not V's copy), so the soft update and the Q target are exercised. All values,
the batches and ε are stored in the fixture; everything runs in float64.

Shapes (small): 2 tasks, obs 2, action 2, latent 3, net_size 8 and an encoder of [6, 6, 6]
(launch_experiment.py hard-codes [200]*3; the code is generic in it), 4 SAC transitions and 5
context transitions per task; one case with the standard actor (spn) and one with the NM actor
(npn, nm size 3). Hyper-parameters are configs/default.py's (discount 0.99, τ 0.005, learning
rates 3e-4, reward scale 5, KL λ 0.1, information bottleneck on, reg weights 1e-3), except that
embedding_batch_size = embedding_mini_batch_size = 5 (one _take_step per _do_training, as the
default's 64/64).

Run (Debian's python3-torch 1.13, numpy 1.24):
  git clone https://github.com/dlpbc/nm-metarl && git -C nm-metarl checkout e90252a
  /usr/bin/python3 tools/golden/pearl_update.py --nm-metarl nm-metarl \
      --out src/neuromod/systems/metarl/pearl/testdata/pearl_golden.json
"""
import argparse
import json
import math
import os
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))

T, OBS, ACT, LATENT, NET, ENC, B, N, NM = 2, 2, 2, 3, 8, 6, 4, 5, 3
SETTINGS = dict(discount=0.99, soft_target_tau=0.005, policy_lr=3e-4, qf_lr=3e-4, vf_lr=3e-4,
                context_lr=3e-4, reward_scale=5.0, kl_lambda=0.1, policy_mean_reg_weight=1e-3,
                policy_std_reg_weight=1e-3)


class FixedNormal:
    """Replaces Normal.rsample/.sample by loc + scale·ε with ε from a list, in call order."""

    def __init__(self, draws):
        self.draws = list(draws)
        self.calls = []

    def install(self):
        dist = torch.distributions.Normal
        self.saved = (dist.rsample, dist.sample)
        fixed = self

        def next_eps(normal):
            shape = tuple(normal.loc.shape)
            eps = fixed.draws.pop(0)
            assert tuple(eps.shape) == shape, (eps.shape, shape)
            fixed.calls.append(shape)
            return eps

        def rsample(self, sample_shape=torch.Size()):
            assert len(sample_shape) == 0
            return self.loc + self.scale * next_eps(self)

        def sample(self, sample_shape=torch.Size()):
            assert len(sample_shape) == 0
            with torch.no_grad():
                return self.loc + self.scale * next_eps(self)

        dist.rsample = rsample
        dist.sample = sample

    def uninstall(self):
        torch.distributions.Normal.rsample, torch.distributions.Normal.sample = self.saved


def fan_uniform(rng, shape):
    if len(shape) == 2:
        bound = math.sqrt(6.0 / (shape[0] + shape[1]))
    else:
        bound = 0.3
    return rng.uniform(-bound, bound, size=shape)


def overwrite(module, rng):
    with torch.no_grad():
        for _, p in module.named_parameters():
            p.copy_(torch.from_numpy(fan_uniform(rng, tuple(p.shape))))


def state(module):
    return {k: v.detach().reshape(-1).tolist() for k, v in module.state_dict().items()}


def shapes(module):
    return {k: list(v.shape) for k, v in module.state_dict().items()}


def flat(t):
    return t.detach().reshape(-1).tolist()


class Env:
    """What MetaRLAlgorithm's constructor reads from an env (its spaces)."""

    def __init__(self):
        from gym.spaces import Box
        self.observation_space = Box(np.zeros(OBS), np.ones(OBS))
        self.action_space = Box(-np.ones(ACT), np.ones(ACT))


def fixed_batches(rng):
    obs = rng.uniform(-1, 1, size=(T, B, OBS))
    actions = rng.uniform(-0.95, 0.95, size=(T, B, ACT))
    rewards = rng.uniform(-1, 0, size=(T, B, 1))
    next_obs = obs + rng.uniform(-0.1, 0.1, size=(T, B, OBS))
    terminals = np.zeros((T, B, 1))
    terminals[0, 1, 0] = 1.0  # one terminal transition: (1 − done) masks V̄
    terminals[1, 3, 0] = 1.0
    context = np.concatenate([rng.uniform(-1, 1, size=(T, N, OBS)),
                              rng.uniform(-0.95, 0.95, size=(T, N, ACT)),
                              rng.uniform(-1, 0, size=(T, N, 1))], axis=2)
    return dict(obs=obs, actions=actions, rewards=rewards, next_obs=next_obs,
                terminals=terminals, context=context)


def run_case(policy_kind, seed):
    from rlkit.torch.networks import FlattenMlp, MlpEncoder
    from rlkit.torch.sac.agent import PEARLAgent
    from rlkit.torch.sac.policies import NMTanhGaussianPolicy, TanhGaussianPolicy
    from rlkit.torch.sac.sac import PEARLSoftActorCritic

    torch.manual_seed(seed)
    rng = np.random.RandomState(seed)
    # launch_experiment.py's networks and construction order.
    encoder = MlpEncoder(hidden_sizes=[ENC] * 3, input_size=OBS + ACT + 1,
                         output_size=2 * LATENT)
    qf1 = FlattenMlp(hidden_sizes=[NET] * 3, input_size=OBS + ACT + LATENT, output_size=1)
    qf2 = FlattenMlp(hidden_sizes=[NET] * 3, input_size=OBS + ACT + LATENT, output_size=1)
    vf = FlattenMlp(hidden_sizes=[NET] * 3, input_size=OBS + LATENT, output_size=1)
    if policy_kind == "npn":
        policy = NMTanhGaussianPolicy(hidden_sizes=[NET] * 3, obs_dim=OBS + LATENT,
                                      latent_dim=LATENT, action_dim=ACT, nm_dim=NM)
    else:
        policy = TanhGaussianPolicy(hidden_sizes=[NET] * 3, obs_dim=OBS + LATENT,
                                    latent_dim=LATENT, action_dim=ACT)
    flags = dict(recurrent=False, use_information_bottleneck=True, sparse_rewards=False,
                 use_next_obs_in_context=False)
    agent = PEARLAgent(LATENT, encoder, policy, **flags)
    algo = PEARLSoftActorCritic(
        env=Env(), train_tasks=list(range(T)), eval_tasks=list(range(T)), latent_dim=LATENT,
        nets=[agent, qf1, qf2, vf], meta_batch=T, batch_size=B, embedding_batch_size=N,
        embedding_mini_batch_size=N, replay_buffer_size=8, **flags, **SETTINGS)

    nets = dict(encoder=encoder, qf1=qf1, qf2=qf2, vf=vf, policy=policy, target_vf=algo.target_vf)
    for name in ["encoder", "qf1", "qf2", "vf", "policy", "target_vf"]:
        overwrite(nets[name], rng)
    initial = {name: state(m) for name, m in nets.items()}

    data = fixed_batches(rng)
    tensors = {k: torch.from_numpy(v) for k, v in data.items()}
    batch = [tensors[k] for k in ["obs", "actions", "rewards", "next_obs", "terminals"]]
    algo.sample_sac = lambda indices: [x.clone() for x in batch]
    algo.sample_context = lambda indices: tensors["context"].clone()

    z_eps = rng.standard_normal((T, LATENT))
    action_eps = rng.standard_normal((T * B, ACT))
    discarded = rng.standard_normal((2 * T, LATENT))
    draws = ([torch.from_numpy(discarded[i]) for i in range(2 * T)] +
             [torch.from_numpy(z_eps[i]) for i in range(T)] + [torch.from_numpy(action_eps)])
    fixed = FixedNormal(draws)
    fixed.install()

    seen = {}

    def hook(name):
        def record(module, inputs, output):
            seen.setdefault(name, []).append(output)
        return record

    for name in ["qf1", "qf2", "vf", "target_vf", "policy"]:
        nets[name].register_forward_hook(hook(name))

    step_grads = {}
    optimisers = dict(encoder=algo.context_optimizer, qf1=algo.qf1_optimizer,
                      qf2=algo.qf2_optimizer, vf=algo.vf_optimizer, policy=algo.policy_optimizer)
    for name, opt in optimisers.items():
        original = opt.step

        def step(name=name, original=original):
            assert name not in step_grads
            step_grads[name] = {k: flat(p.grad) for k, p in nets[name].named_parameters()}
            return original()

        opt.step = step

    algo._do_training(list(range(T)))
    fixed.uninstall()
    assert not fixed.draws and len(fixed.calls) == 3 * T + 1, fixed.calls

    stats = algo.eval_statistics
    out_pi = seen["policy"][0]
    q1_pred, q2_pred = seen["qf1"][0], seen["qf2"][0]
    target_v = seen["target_vf"][0]
    r = tensors["rewards"].reshape(T * B, 1) * SETTINGS["reward_scale"]
    d = tensors["terminals"].reshape(T * B, 1)
    q_target = r + (1.0 - d) * SETTINGS["discount"] * target_v
    q1_loss = torch.mean((q1_pred - q_target) ** 2).item()
    q2_loss = torch.mean((q2_pred - q_target) ** 2).item()
    assert abs(q1_loss + q2_loss - float(stats["QF Loss"])) <= 1e-12 * abs(q1_loss + q2_loss)
    kl = agent.compute_kl_div().item()

    return dict(
        name=policy_kind,
        policy=policy_kind,
        shapes={name: shapes(m) for name, m in nets.items()},
        initial=initial,
        batch={k: v.reshape(-1).tolist() for k, v in data.items()},
        z_eps=z_eps.reshape(-1).tolist(),
        action_eps=action_eps.reshape(-1).tolist(),
        posterior_mean=flat(agent.z_means),
        posterior_variance=flat(agent.z_vars),
        z=flat(agent.z),
        kl_div=kl,
        kl_loss=float(stats["KL Loss"]),
        q1_pred=flat(q1_pred),
        q2_pred=flat(q2_pred),
        v_pred=flat(seen["vf"][0]),
        target_v=flat(target_v),
        new_actions=flat(out_pi[0]),
        policy_mean=flat(out_pi[1]),
        policy_log_std=flat(out_pi[2]),
        log_pi=flat(out_pi[3]),
        min_q_new=flat(torch.min(seen["qf1"][1], seen["qf2"][1])),
        q1_loss=q1_loss,
        q2_loss=q2_loss,
        qf_loss=float(stats["QF Loss"]),
        vf_loss=float(stats["VF Loss"]),
        policy_loss=float(stats["Policy Loss"]),
        step_order=list(step_grads),  # the order the optimisers stepped in
        step_grads=step_grads,
        after={name: state(m) for name, m in nets.items()},
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--nm-metarl", required=True, help="checkout of dlpbc/nm-metarl")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    sys.path.insert(0, os.path.join(HERE, "pearl_shims"))
    sys.path.insert(0, os.path.join(os.path.abspath(args.nm_metarl), "nm_oyster"))
    torch.set_default_dtype(torch.float64)
    cases = [run_case("spn", 11), run_case("npn", 12)]
    golden = dict(
        source="dlpbc/nm-metarl e90252a nm_oyster (rlkit sac.py, agent.py, policies.py, "
               "networks.py, nmlinear.py, distributions.py), run by tools/golden/pearl_update.py",
        dims=dict(tasks=T, obs=OBS, action=ACT, latent=LATENT, net_size=NET, encoder_size=ENC,
                  batch=B, context=N, nm_size=NM),
        settings=SETTINGS,
        cases=cases)
    with open(args.out, "w") as f:
        json.dump(golden, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
