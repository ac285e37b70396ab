#!/usr/bin/env python3
"""Golden CAVIA meta-updates computed by the authors' own code, for cavia_golden_test.cc.

The reference is dlpbc/nm-metarl e90252a, `nm_cavia/rl/` (a fork of lmzintgraf/cavia 91f093a
whose algorithm files are unchanged): `metalearner.py` (MetaLearner: adapt, surrogate_loss,
kl_divergence, hessian_vector_product, step), `policies/categorical_mlp.py`,
`policies/normal_mlp.py`, `policies/nmlinear.py`, `baseline.py`, `episode.py`,
`rl_utils/optimization.py`, `rl_utils/torch_utils.py`. This script imports those modules from a
checkout and calls them; it contains no copy of them. Only three shims are installed first:

* `torch.gels` (removed from PyTorch after 1.1) solves the baseline's normal equations through
  `torch.linalg.lstsq`, which returns the same least-squares solution for the square, regularised
  system `baseline.py` passes.
* `conjugate_gradient`'s result is cast to the default dtype: it keeps its iterate in float32
  (`.float()`), and in a float64 run `step`'s torch.dot(stepdir, Hv) rejects the mix (a no-op in
  float32; the iterate itself stays float32, as written).
* `policies.nmlinear.NMLinearReduced`, which `categorical_mlp.py` imports but `nmlinear.py` lacks
  at e90252a: a subclass of the file's NMLinear (std / in_nm / out_nm linear layers with biases,
  the structure a public copy of the missing class has). The categorical policies only use its
  parameters; their forward pass is written out in `categorical_mlp.py`.

For each case (SPN, NPN hard gate, NPN soft gate on a CT-graph d2-like discrete batch; SPN and NPN
hard gate on a 2D-navigation-like Gaussian batch) it records: the inner loss and the adapted
context of every task (`MetaLearner.adapt`), the surrogate loss and its gradient
(`surrogate_loss` + `torch.autograd.grad`, as `step` does), one damped Hessian-vector product
(`hessian_vector_product(damping=cg_damping)`) for a fixed vector, the conjugate-gradient
direction, ½sᵀHs and the Lagrange multiplier, and the outcome of `MetaLearner.step` (accepted step
size, improvement, KL; the parameters after the step are checked here to equal
θ_old − α·s/λ, so the test rebuilds them from the recorded s, λ and α). The direction and the
step are recorded for GOLDEN_CG_ITERS = 3 CG iterations (see there why not 10); the scripts'
10-iteration step is recorded by its scalars (`cg10`).

Everything is computed in float64 (the reference's code runs as written, with the default dtype
set to float64; its hard-coded float32 spots — the CG iterate, the GAE buffer, the episode
arrays — stay float32), so the recorded values are the reference's algorithm without float32
noise; `--dtype float32` reruns it in float32 and prints how far that lands from float64.

Initial parameters and the product's vector are not stored: they are drawn, slot by slot in
neuromod's layout order (= the reference's state-dict names; `sigma` last), from a splitmix64
stream, u = (z >> 11)·2⁻⁵³: weights (2u − 1)·sqrt(6 / (fan_in + fan_out)) (Xavier-uniform's
range), biases (2u − 1)·0.1 and log-std (2u − 1)·0.3 (non-zero, unlike the reference's zero
init, so that every parameter's path is exercised), rounded to float32; the vector (2u − 1).
The episodes are stored. They come from fixed behaviour policies (a mixture of the task's
correct action and uniform actions on the CT-graph; a noisy goal-seeking Gaussian with unclipped
actions stored on the plane, per-episode horizons of 4–8 steps) so that the batch has successes,
wrong leaves, crashes and varying lengths. The objective's π_old is the policy at θ_old (as in
the reference), so the behaviour policy does not enter any recorded quantity.

Run (Debian's python3-torch 1.13, numpy 1.24):
  git clone https://github.com/dlpbc/nm-metarl && git -C nm-metarl checkout e90252a
  /usr/bin/python3 tools/golden/cavia_update.py --nm-metarl nm-metarl \
      --out src/neuromod/systems/metarl/cavia/testdata/cavia_golden.json
"""
import argparse
import contextlib
import io
import json
import math
import os
import re
import sys

import numpy as np
import torch

MASK64 = (1 << 64) - 1

SETTINGS = dict(gamma=0.95, tau=1.0, fast_lr=0.5, max_kl=1e-2, cg_iters=10, cg_damping=1e-5,
                ls_max_steps=15, ls_backtrack_ratio=0.8)  # arguments.py defaults / the scripts
# CG iterations of the step whose direction and parameters are recorded. The KL Hessian of these
# batches has rank ≤ ~55 of P (the other eigenvalues are the damping 1e-5), and from about the
# 6th iteration the reference's own float64 CG moves by 1e-2..1e-1 when its products are
# perturbed at float32 rounding (1e-7), so the 10-iteration direction is not a float32-testable
# quantity; its step's outcome is recorded as `cg10` (scalars).
GOLDEN_CG_ITERS = 3


class SplitMix64:
    def __init__(self, seed):
        self.state = seed & MASK64

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)

    def uniform(self):
        return (self.next() >> 11) * (1.0 / (1 << 53))


def layout(spec):
    """neuromod's flat layout (mlp_layout.h): [(name, shape)] in order."""
    slots = []
    fan_in = spec["obs_dim"] + spec["context_dim"]
    for l, out in enumerate(spec["hidden"]):
        p = "layer%d." % (l + 1)
        if spec["nm_size"] > 0:
            nm = spec["nm_size"]
            slots += [(p + "std.weight", [out, fan_in]), (p + "std.bias", [out]),
                      (p + "in_nm.weight", [nm, fan_in]), (p + "in_nm.bias", [nm]),
                      (p + "out_nm.weight", [out, nm]), (p + "out_nm.bias", [out])]
        else:
            slots += [(p + "weight", [out, fan_in]), (p + "bias", [out])]
        fan_in = out
    a = spec["action_dim"]
    name = "mu" if spec["head"] == "gaussian" else "layer%d" % (len(spec["hidden"]) + 1)
    slots += [(name + ".weight", [a, fan_in]), (name + ".bias", [a])]
    if spec["head"] == "gaussian":
        slots.append(("sigma", [a]))
    return slots


def initial_theta(slots, seed):
    rng = SplitMix64(seed)
    values = []
    for name, shape in slots:
        n = int(np.prod(shape))
        if name.endswith("weight"):
            scale = math.sqrt(6.0 / (shape[0] + shape[1]))
        elif name == "sigma":
            scale = 0.3
        else:
            scale = 0.1
        values += [float(np.float32((2.0 * rng.uniform() - 1.0) * scale)) for _ in range(n)]
    return values


def fixed_vector(n, seed):
    rng = SplitMix64(seed)
    return [float(np.float32(2.0 * rng.uniform() - 1.0)) for _ in range(n)]


# ---------------------------------------------------------------- recorded batches

CT_D, CT_B = 2, 2  # ctgraph.json (d2): delay 2..8, decision 9..11, graph end 12..15, 16 images
CT_START = {1: 2, 2: 9, 3: 12}
CT_SIZE = {1: 7, 2: 3, 3: 4}
CT_OBS = 17


def ct_image(kind, path):
    """Image index of a node (docs/metarl.md: the CT-graph's X() in MDP mode)."""
    if kind == 0:
        return 0
    ident = [0] * (CT_D + 2)
    k = len(path)
    if k > 0:
        ident[CT_D - k] = 1
        ident[CT_D - k + 1:CT_D + 1] = path
    n = sum(ident[i] * CT_B ** (CT_D - i) for i in range(CT_D + 1))
    return (max(n - 1, 0) % CT_SIZE[kind]) + CT_START[kind]


def ct_observation(kind, path, reward):
    o = np.zeros(CT_OBS, dtype=np.float32)
    o[ct_image(kind, path)] = 254
    if kind == 3:
        o[-1] = 254 * reward
    return list(map(float, o / np.float32(255.0)))


def ct_episode(goal, rng, p_correct):
    """One episode: home → wait → (decision → wait)×D → graph end → reset."""
    kind, path, obs, acts, rews = 0, [], [], [], []
    reward_at_end = 0.0
    while True:
        obs.append(ct_observation(kind, path, reward_at_end))
        if kind == 0 or kind == 3:
            correct = int(rng.randint(CT_B + 1))
        elif kind == 1:
            correct = 0
        else:
            correct = goal[len(path)] + 1
        a = correct if rng.rand() < p_correct else int(rng.randint(CT_B + 1))
        acts.append(a)
        if kind == 0:
            kind, r, done = 1, 0.0, False
        elif kind == 3:
            r, done = 0.0, True
        elif kind == 1 and a == 0:
            if len(path) < CT_D:
                kind, r, done = 2, 0.0, False
            else:
                reward_at_end = float(path == list(goal))
                kind, r, done = 3, reward_at_end, False
        elif kind == 2 and a > 0:
            path = path + [a - 1]
            kind, r, done = 1, 0.0, False
        else:
            r, done = -0.01, True  # crash
        rews.append(r)
        if done:
            return dict(obs=obs, actions=acts, rewards=rews)


def ct_batch(seed=7, goals=((0, 1), (1, 0), (1, 1)), batch=5):
    rng = np.random.RandomState(seed)
    tasks = []
    for g in goals:
        tasks.append(dict(goal=list(g),
                          train=[ct_episode(g, rng, 0.55) for _ in range(batch)],
                          valid=[ct_episode(g, rng, 0.7) for _ in range(batch)]))
    return dict(obs_dim=CT_OBS, action="discrete", action_dim=CT_B + 1, tasks=tasks)


def nav_episode(goal, rng, horizon, gain):
    s = np.zeros(2, dtype=np.float32)
    obs, acts, rews = [], [], []
    for _ in range(horizon):
        obs.append(list(map(float, s)))
        d = goal - s
        a = (gain * d / (np.linalg.norm(d) + 1e-8) + 0.4 * rng.randn(2)).astype(np.float32)
        acts.append(list(map(float, a)))
        s = (s + np.clip(a, -0.1, 0.1)).astype(np.float32)
        dist = goal - s
        rews.append(float(np.float32(-np.sqrt(dist[0] ** 2 + dist[1] ** 2))))
        if abs(dist[0]) < 0.01 and abs(dist[1]) < 0.01:
            break
    return dict(obs=obs, actions=acts, rewards=rews)


def nav_batch(seed=11, tasks=3, batch=4):
    rng = np.random.RandomState(seed)
    out = []
    for _ in range(tasks):
        goal = rng.uniform(-0.5, 0.5, size=2).astype(np.float32)
        out.append(dict(goal=list(map(float, goal)),
                        train=[nav_episode(goal, rng, int(rng.randint(4, 9)), 0.1)
                               for _ in range(batch)],
                        valid=[nav_episode(goal, rng, int(rng.randint(4, 9)), 0.3)
                               for _ in range(batch)]))
    return dict(obs_dim=2, action="continuous", action_dim=2, tasks=out)


# ---------------------------------------------------------------- the reference's code

def import_reference(root):
    rl = os.path.join(root, "nm_cavia", "rl")
    if not os.path.isdir(rl):
        sys.exit("no nm_cavia/rl under %s (a checkout of dlpbc/nm-metarl e90252a)" % root)
    sys.path.insert(0, rl)
    # Shim 1: torch.gels(B, A) -> (X, _) with A X = B in the least-squares sense.
    torch.gels = lambda b, a: (torch.linalg.lstsq(a, b).solution, None)
    # Shim 2: the missing NMLinearReduced (same sub-layers as NMLinear, biases on).
    import policies.nmlinear as nmlinear

    class NMLinearReduced(nmlinear.NMLinear):
        def __init__(self, in_features, out_features, nm_features, bias=True, gating="soft"):
            super().__init__(in_features, out_features, nm_features, bias=bool(bias),
                             gating=gating)

    nmlinear.NMLinearReduced = NMLinearReduced
    import baseline
    import episode
    import metalearner

    # Shim 3 (float64 runs only): conjugate_gradient keeps its iterate in float32 (`.float()`)
    # and MetaLearner.step dots that iterate with a float64 product, which torch.dot rejects; the
    # result is cast to the default dtype (a no-op in float32).
    solve = metalearner.conjugate_gradient
    metalearner.conjugate_gradient = lambda *a, **k: solve(*a, **k).to(torch.get_default_dtype())
    import rl_utils.optimization as optimization
    from policies import categorical_mlp, normal_mlp
    return dict(baseline=baseline, episode=episode, metalearner=metalearner,
                optimization=optimization, categorical=categorical_mlp, normal=normal_mlp)


def make_policy(ref, spec):
    common = dict(input_size=spec["obs_dim"], output_size=spec["action_dim"], device="cpu",
                  hidden_sizes=tuple(spec["hidden"]), num_context_params=spec["context_dim"])
    nm = dict(nm_size=spec["nm_size"], nm_gate=spec["gate"])
    if spec["head"] == "categorical":
        mod = ref["categorical"]
        if spec["nm_size"] > 0:
            return mod.NMCaviaCategoricalMLPPolicy(**common, **nm)
        return mod.CaviaCategoricalMLPPolicy(**common)
    mod = ref["normal"]
    if spec["nm_size"] > 0:
        return mod.NMCaviaMLPPolicy(**common, **nm)
    return mod.CaviaMLPPolicy(**common)


def to_episodes(ref, episodes, gamma, dtype):
    """The reference's BatchEpisodes filled with recorded episodes, tensors cast to `dtype`."""
    be = ref["episode"].BatchEpisodes(batch_size=len(episodes), gamma=gamma)
    for b, ep in enumerate(episodes):
        for o, a, r in zip(ep["obs"], ep["actions"], ep["rewards"]):
            be.append([np.array(o, np.float32)], [np.array(a, np.float32)],
                      [np.array(r, np.float32)], [b])
    obs, act, rew, mask, ret = be.observations, be.actions, be.rewards, be.mask, be.returns
    be._observations, be._actions, be._rewards = obs.to(dtype), act.to(dtype), rew.to(dtype)
    be._mask, be._returns = mask.to(dtype), ret.to(dtype)
    return be


def run_case(ref, spec, batch, theta_seed, vector_seed, dtype):
    from torch.nn.utils.convert_parameters import parameters_to_vector, vector_to_parameters
    torch.set_default_dtype(dtype)
    slots = layout(spec)
    theta = initial_theta(slots, theta_seed)
    policy = make_policy(ref, spec).to(dtype)
    named = dict(policy.named_parameters())
    assert sorted(named) == sorted(n for n, _ in slots), (sorted(named), slots)
    offset, ours = 0, {}
    for name, shape in slots:
        n = int(np.prod(shape))
        ours[name] = (offset, n)
        with torch.no_grad():
            named[name].copy_(torch.tensor(theta[offset:offset + n], dtype=dtype).view(shape))
        offset += n
    ref_names = [n for n, _ in policy.named_parameters()]  # the reference's vector order

    def to_ours(vec):
        vec = vec.detach().to(torch.float64).tolist()
        out, k = [0.0] * offset, 0
        for name in ref_names:
            o, n = ours[name]
            out[o:o + n] = vec[k:k + n]
            k += n
        return out

    def to_ref(values):
        parts = [torch.tensor(values[ours[n][0]:ours[n][0] + ours[n][1]], dtype=dtype)
                 for n in ref_names]
        return torch.cat(parts)

    g = SETTINGS["gamma"]
    baseline = ref["baseline"].LinearFeatureBaseline(spec["obs_dim"]).to(dtype)
    learner = ref["metalearner"].MetaLearner(None, policy, baseline, gamma=g,
                                             fast_lr=SETTINGS["fast_lr"], tau=SETTINGS["tau"])
    episodes = [(to_episodes(ref, t["train"], g, dtype), to_episodes(ref, t["valid"], g, dtype))
                for t in batch["tasks"]]
    out = dict(inner_loss=[], adapted_context=[])
    for train, _ in episodes:
        policy.reset_context()
        _, loss = learner.adapt(train)
        out["inner_loss"].append(loss.item())
        out["adapted_context"].append(policy.context_params.detach().tolist())
    # MetaLearner.step's quantities, computed by the same calls step makes.
    old_loss, _, _ = learner.surrogate_loss(episodes)
    grads = parameters_to_vector(torch.autograd.grad(old_loss, policy.parameters()))
    hvp = learner.hessian_vector_product(episodes, damping=SETTINGS["cg_damping"])
    v = fixed_vector(offset, vector_seed)
    hv = hvp(to_ref(v))
    out.update(loss=old_loss.item(), gradient=to_ours(grads), hvp=to_ours(hv))
    # The step with GOLDEN_CG_ITERS iterations (vectors recorded) and with the scripts' 10.
    theta_old = parameters_to_vector(policy.parameters()).detach().clone()
    for iters in (GOLDEN_CG_ITERS, SETTINGS["cg_iters"]):
        vector_to_parameters(theta_old.clone(), policy.parameters())
        r = trpo_step(ref, learner, policy, episodes, hvp, grads, iters, dtype)
        if iters == GOLDEN_CG_ITERS:
            out.update(cg_direction=to_ours(r.pop("stepdir")), **r)
        else:
            r.pop("stepdir")
            out["cg%d" % iters] = r
    return out


def trpo_step(ref, learner, policy, episodes, hvp, grads, cg_iters, dtype):
    """The CG direction, shs and λ as MetaLearner.step computes them, then step() itself."""
    from torch.nn.utils.convert_parameters import parameters_to_vector
    stepdir = ref["metalearner"].conjugate_gradient(hvp, grads, cg_iters=cg_iters)
    shs = 0.5 * torch.dot(stepdir, hvp(stepdir))
    lagrange = torch.sqrt(shs / SETTINGS["max_kl"])
    old = parameters_to_vector(policy.parameters()).detach().clone()
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):  # step() prints improve / kl / step_size
        learner.step(episodes, max_kl=SETTINGS["max_kl"], cg_iters=cg_iters,
                     cg_damping=SETTINGS["cg_damping"], ls_max_steps=SETTINGS["ls_max_steps"],
                     ls_backtrack_ratio=SETTINGS["ls_backtrack_ratio"])
    text = printed.getvalue()
    accepted = "no update?" not in text
    step_size = float(re.search(r"step_size: (\S+)", text).group(1))
    improve = float(re.search(r"improve: (\S+)", text).group(1))
    kl = float(re.search(r"kl: (\S+)", text).group(1))
    new = parameters_to_vector(policy.parameters()).detach()
    expected = old - (step_size * stepdir / lagrange if accepted else 0.0)
    err = (new - expected).abs().max().item() / max((new - old).abs().max().item(), 1e-30)
    if accepted and err > 1e-6:
        # float32: the reference's own recomputation inside step() lands elsewhere (see
        # --dtype); a float64 fixture must not.
        assert dtype != torch.float64, "step() moved θ away from θ_old − α·s/λ: %g" % err
        print("warning: step() moved θ away from θ_old − α·s/λ by %g (relative)" % err,
              file=sys.stderr)
    tries = (round(math.log(step_size) / math.log(SETTINGS["ls_backtrack_ratio"])) + 1
             if accepted else SETTINGS["ls_max_steps"])
    return dict(stepdir=stepdir, shs=shs.item(), lagrange=lagrange.item(), accepted=accepted,
                step_size=step_size if accepted else 0.0, line_search_tries=tries,
                improve=improve if accepted else 0.0, kl=kl if accepted else 0.0)


CASES = [
    ("ct-spn", "ctgraph", dict(nm_size=0, gate="hard")),
    ("ct-npn-hard", "ctgraph", dict(nm_size=4, gate="hard")),
    ("ct-npn-soft", "ctgraph", dict(nm_size=4, gate="soft")),
    ("nav-spn", "nav2d", dict(nm_size=0, gate="hard")),
    ("nav-npn-hard", "nav2d", dict(nm_size=3, gate="hard")),
]


def spec_for(batch_name, batch, extra):
    ct = batch_name == "ctgraph"
    spec = dict(obs_dim=batch["obs_dim"], context_dim=4 if ct else 3, hidden=[16, 12],
                head="categorical" if ct else "gaussian", action_dim=batch["action_dim"])
    spec.update(extra)
    return spec


def compact(x):
    """Numbers with 9 significant digits (well below the test's 1e-4 tolerance)."""
    if isinstance(x, float):
        return float("%.9g" % x)
    if isinstance(x, list):
        return [compact(v) for v in x]
    if isinstance(x, dict):
        return {k: compact(v) for k, v in x.items()}
    return x


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--nm-metarl", required=True, help="checkout of dlpbc/nm-metarl e90252a")
    parser.add_argument("--out", help="fixture to write (JSON)")
    parser.add_argument("--dtype", choices=["float64", "float32"], default="float64")
    args = parser.parse_args()
    ref = import_reference(args.nm_metarl)
    batches = dict(ctgraph=ct_batch(), nav2d=nav_batch())
    dtype = torch.float64 if args.dtype == "float64" else torch.float32
    cases = []
    for i, (name, batch_name, extra) in enumerate(CASES):
        spec = spec_for(batch_name, batches[batch_name], extra)
        result = run_case(ref, spec, batches[batch_name], 1000 + i, 2000 + i, dtype)
        cases.append(dict(name=name, batch=batch_name, spec=spec, theta_seed=1000 + i,
                          vector_seed=2000 + i, **result))
        print("%-13s P=%4d loss=%.6g shs=%.6g accepted=%s alpha=%.6g tries=%d" % (
            name, len(result["gradient"]), result["loss"], result["shs"], result["accepted"],
            result["step_size"], result["line_search_tries"]), file=sys.stderr)
    fixture = dict(
        generator="tools/golden/cavia_update.py",
        reference="dlpbc/nm-metarl e90252a nm_cavia/rl (metalearner.py, policies/, baseline.py, "
                  "episode.py, rl_utils/)",
        dtype=args.dtype, settings=dict(SETTINGS, golden_cg_iters=GOLDEN_CG_ITERS),
        batches=batches, cases=cases)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(compact(fixture), f, separators=(",", ":"))
            f.write("\n")
    return fixture


if __name__ == "__main__":
    main()
