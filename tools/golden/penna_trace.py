#!/usr/bin/env python3
"""Trace fixture of PENN-A's fitness evaluation, recorded with the authors' code.

Runs dlpbc/penn-a at commit 1f11e03 (`core/agent.py` Agent, `utils/ctgraph/utils.py`
evaluate_agents / evaluate_agent / run_episode, `core/nn_feature_extractor.py`
AutoEncoderFeatureExtractor, the CT-graph of `ctgraphenv/gym_CTgraph` with
`envs_config/ctgraph/graph_depth2.json`) unchanged; only gym and graphviz are replaced by the
stand-ins in tools/golden/penna_shims/. The authors' functions are called as they are; the
trace comes from wrappers around Agent.perform_action / Agent.reset, the environment's step
and the module-level run_episode, which draw no random numbers.

Fixed inputs:
  - autoencoder: the reference's [144, 64, 16] FC autoencoder with the encoder weights set by a
    formula (EncoderWeight below; the C++ test can rebuild them);
  - schedule: 4 trials x 100 episodes, switch points and goals drawn as train_ctgraph.py draws
    them (np.random.seed(SCHEDULE_SEED)), goal switches included;
  - genomes: hand-written ones and ones drawn by the reference's own Agent constructor
    (generation-0 genomes, offspring after clone_with_mutate, with and without modulatory
    neurons, with inserted neurons);
  - transmission noise 0.001 as in train_ctgraph.py: np.random.seed(noise_seed) right before
    each genome's evaluation (nothing else draws from numpy's global stream during it), so the
    C++ test replays the noise with its numpy RandomState.

Recorded per genome: per step (every step of the whole schedule, per episode in compact form)
the observation id, the noisy output y, the action and reward; per episode the sums over its
steps of every neuron's activation and modulation and of |dW| (the Hebbian change), and the
sum of |W| at its end; full per-step detail (activations, modulations, the lifetime weight
matrix) for a few episodes (trial 0's first, the one before the switch and the switch one);
the per-trial rewards and the fitness (evaluate_agents: mean over trials).

Observation ids are neuromod's CT-graph task ids (evolution/task_env.cc): 3 * image + variant,
variant 1 / 2 = a leaf image with the reward cue at 0 / 254.

Usage (Debian python3-numpy, python3-torch, python3-skimage):
  git -C <penn-a clone> archive 1f11e03 | tar -x -C /tmp/penn-a
  /usr/bin/python3 tools/golden/penna_trace.py --penna-a /tmp/penn-a \
      --out src/neuromod/evolution/testdata/penna_trace_d2.json
"""
import argparse
import json
import math
import os
import sys
import tempfile

SCHEDULE_SEED = 20261220
TRIALS, EPISODES = 4, 100
NOISE = 0.001
REFRESH = 5


def EncoderWeight(layer, row, col):
    """Encoder weight of `layer` (0: 144->64, 1: 64->16) at [row=output, col=input]."""
    if layer == 0:
        return 0.2 * math.sin(0.61 * row + 3.7 * col + 0.1)
    return 0.5 * math.sin(1.3 * row + 2.7 * col + 1.1)


def EncoderBias(layer, row):
    if layer == 0:
        return 0.05 * math.cos(0.9 * row)
    return 0.1 * math.cos(1.7 * row + 0.3)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--penna-a", required=True, help="checkout of dlpbc/penn-a 1f11e03")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    ref = os.path.abspath(args.penna_a)
    out_path = os.path.abspath(args.out)
    shims = os.path.join(os.path.dirname(os.path.abspath(__file__)), "penna_shims")
    sys.path[:0] = [shims, ref, os.path.join(ref, "ctgraphenv")]
    os.chdir(tempfile.mkdtemp())  # CTgraph_images saves './.npy' in the working directory

    import numpy as np
    import torch
    import gym_CTgraph  # noqa: F401  (registers CTgraph-v0 with the gym stand-in)
    from gym_CTgraph.CTgraph_conf import CTgraph_conf
    from gym_CTgraph.CTgraph_images import CTgraph_images
    import gym
    from core.agent import Agent
    from core.evolution import Evolution
    from core.nn_feature_extractor import AutoEncoderFeatureExtractor
    import utils.ctgraph.utils as cu

    conf = CTgraph_conf(os.path.join(ref, "envs_config/ctgraph/graph_depth2.json")).getParameters()
    env = gym.make("CTgraph-v0")
    images = CTgraph_images(conf)
    env.init(conf, images)
    goals = cu.get_goals(conf["graph_shape"]["depth"])

    # --- the fixed autoencoder -------------------------------------------------------------
    torch.manual_seed(0)
    fe = AutoEncoderFeatureExtractor([144, 64, 16])
    with torch.no_grad():
        for layer, module in enumerate(fe.encoder.fc_layers):
            w = [[EncoderWeight(layer, r, c) for c in range(module.in_features)]
                 for r in range(module.out_features)]
            module.weight.copy_(torch.tensor(w, dtype=torch.float64).float())
            module.bias.copy_(torch.tensor([EncoderBias(layer, r)
                                            for r in range(module.out_features)],
                                           dtype=torch.float64).float())

    # --- observation table: the images the environment emits -------------------------------
    table = {}  # id -> bytes
    for img in range(conf["image_dataset"]["nr_of_images"]):
        base = images.getNoisyImage(img).astype(np.uint8)
        table[3 * img] = base
        if img == 4:  # graph end: the reward cue variants
            table[3 * img + 1] = images.add_reward_cue(images.getNoisyImage(img), 0.0)
            table[3 * img + 2] = images.add_reward_cue(images.getNoisyImage(img), 1.0)

    def ObsId(obs):
        flat = np.asarray(obs).astype(np.uint8).ravel()
        for k, v in table.items():
            if np.array_equal(v.ravel(), flat):
                return k
        raise RuntimeError("unknown observation")

    # Latents and network inputs exactly as run_episode computes them (for the fixture).
    latents, inputs = {}, {}
    for k, v in table.items():
        obs = (v.ravel() / 255.).astype(np.float32)[None]
        with torch.no_grad():
            fe(torch.tensor(obs))
            z = fe.get_latent_features().detach().cpu().numpy()[0].ravel()
        latents[k] = z.copy()
        eps = 1e-5
        z[z == 0.] = eps
        z = z / (z.max() + eps)
        z = np.log(z / (1. - z))
        z[z > 1.] = 1.
        z[z <= 0.] = 0.
        inputs[k] = z.astype(np.float32)

    # --- schedule, drawn as train_ctgraph.py does -----------------------------------------
    np.random.seed(SCHEDULE_SEED)
    m = 2 if EPISODES < 20 else 15
    swap_range = int((EPISODES / 2.) - m), int((EPISODES / 2.) + m + 1)
    swap_points = np.random.randint(low=swap_range[0], high=swap_range[1], size=TRIALS)
    trials_goals = []
    for _ in range(TRIALS):
        g = cu.sample_goal(goals)
        trials_goals.append((g, cu.sample_goal(goals, prev_goal=g)))

    def LeafIndex(path):
        return int(sum(int(b) << (len(path) - 1 - i) for i, b in enumerate(path)))

    # --- genomes ------------------------------------------------------------------------------
    def AgentArgs(standard, modulatory, **extra):
        a = {"n_input_neurons": 16, "n_output_neurons": 1,
             "other_neurons_info": {Agent.STANDARD_NEURON: standard,
                                    Agent.MODULATORY_NEURON: modulatory},
             "bias": True, "plasticity": True, "refresh_rate": REFRESH, "noise": NOISE}
        a.update(extra)
        return a

    def Frozen(agent):
        """The same genome as an Agent whose constructor applies no operator and no mutation."""
        p = agent.get_params_copy()
        p.update(insert_prob=0., duplicate_prob=0., delete_prob=0., disable_mutation=True)
        return Agent(**p)

    def FromPhenotype(standard, modulatory, weights, rule):
        """Hand-written genome given as phenotype weights W (genes = cbrt(W / 10))."""
        n = 17 + 1 + standard + modulatory
        types = np.zeros(n, dtype=np.uint8)
        types[18 + standard:] = 1
        genes = np.zeros((n, 1 + standard + modulatory))
        for (r, c), w in weights.items():
            genes[r, c] = np.cbrt(w / 10.)
        return Agent(**AgentArgs(standard, modulatory, nn_genome=genes,
                                 update_rule_genome=np.array(rule, dtype=np.float32),
                                 neuron_type_genome=types, insert_prob=0., duplicate_prob=0.,
                                 delete_prob=0., disable_mutation=True))

    # Hand genome (for the inputs of the encoder above: input 3 is on only at the decision point,
    # 7 at the decision point and the unrewarded leaf, 0 off there): the output goes left at
    # decision points and waits elsewhere; modulatory neuron 4 (row 21) fires on the
    # unrewarded leaf and gates the plasticity of the output's incoming links (D > 0 moves
    # them, so the choices change after failures); hidden neuron 1 (row 18) has a self loop.
    hand = {(3, 0): -2.5, (16, 0): 0.2, (7, 4): 4.0, (3, 4): -4.0, (0, 4): -2.0,
            (21, 0): 3.0, (16, 1): -0.8, (18, 1): 2.0, (18, 0): 0.9, (17, 1): -1.2,
            (21, 1): -1.5, (15, 2): 1.0, (19, 0): -0.5, (19, 2): 0.6}
    rule = [0.6, -0.4, 0.3, 0.5, 0.4]
    genomes = []
    genomes.append(("hand_modulated", FromPhenotype(3, 3, hand, rule)))
    hand_nomod = {k: v for k, v in hand.items() if k[1] < 4 and k[0] < 21}
    genomes.append(("hand_no_modulatory", FromPhenotype(3, 0, hand_nomod, rule)))

    np.random.seed(1001)
    gen0 = Agent(**AgentArgs(3, 3))  # generation 0: zero genome + mutation with P = 10
    genomes.append(("random_gen0", Frozen(gen0)))
    np.random.seed(1002)
    gen0_nomod = Agent(**AgentArgs(3, 0))
    genomes.append(("random_gen0_no_modulatory", Frozen(gen0_nomod)))
    # Offspring lineage: 40 rounds of clone_with_mutate (topology operators and P = 180
    # mutation) from a generation-0 genome, plus four inserted neurons (two of each type) so
    # that the network has 11 non-input neurons (more than one block of 8 in neuromod).
    np.random.seed(1003)
    lineage = Agent(**AgentArgs(3, 3))
    for _ in range(40):
        lineage = lineage.clone_with_mutate(deepcopy=True)
    for t in (0, 1, 0, 1):
        lineage.insert_neuron(t)
    lineage.mutate(10)
    genomes.append(("lineage_inserted", Frozen(lineage)))
    # Dense genome: every gene uniform in [-1, 1] (strong weights, saturated plastic dynamics).
    np.random.seed(1004)
    dense = Frozen(Agent(**AgentArgs(3, 3)))
    dense.nn_genome = np.random.uniform(-1., 1., size=dense.nn_genome.shape)
    dense.update_rule_genome = np.random.uniform(-1., 1., size=5).astype(np.float32)
    dense.reset()
    genomes.append(("random_dense", dense))
    # Evolved genome: 6 generations of the reference's own GA (Evolution.selection and
    # produce_next_generation: clones, crossover, topology operators, mutation, elitism) with
    # population 30 on a 2-trial x 30-episode schedule and the fixed (untrained) autoencoder;
    # the best of the last generation.
    np.random.seed(1005)
    evo = Evolution(Agent, AgentArgs(3, 3), 30)
    short_swaps = np.random.randint(low=10, high=21, size=2)
    short_goals = []
    for _ in range(2):
        g = cu.sample_goal(goals)
        short_goals.append((g, cu.sample_goal(goals, prev_goal=g)))
    short_buffer = cu.ObservationBuffer(30 * 30 * 2 * 10, (144,))
    for generation in range(6):
        cu.evaluate_agents(evo.population, env, 2, 30, short_goals, short_swaps, fe,
                           torch.device("cpu"), short_buffer)
        if generation < 5:
            evo.selection()
            evo.produce_next_generation()
    genomes.append(("evolved_reference_ga", Frozen(evo.get_n_fittest_individuals(1)[0])))

    # --- instrumented evaluation --------------------------------------------------------------
    orig_run_episode = cu.run_episode

    def Evaluate(name, agent, noise_seed, detail_episodes):
        rec = {"trial": -1, "episode": -1, "steps": [], "episodes": [], "detail": []}

        def Reset(orig=agent.reset):
            orig()
            rec["trial"] += 1
            rec["episode"] = -1

        def PerformAction(inputs_, orig=agent.perform_action):
            w_before = agent.nn_phenotype.astype(np.float64).copy()
            y = orig(inputs_)
            w = agent.nn_phenotype.astype(np.float64)
            types = sorted(set(agent.neuron_type_genome))
            internal = agent.neurons_internal_value
            if Agent.MODULATORY_NEURON in types and agent.plasticity:
                mod = np.tanh(internal[:, types.index(Agent.MODULATORY_NEURON)] / 2.)
            else:
                mod = np.zeros(agent.n_non_input_neurons)
            rec["steps"].append({"o": np.asarray(agent.neurons_output, np.float64).copy(),
                                 "mod": np.asarray(mod, np.float64), "y": float(y[0]),
                                 "dw": float(np.abs(w - w_before).sum()), "w": w.copy(),
                                 "in": np.asarray(inputs_, np.float32).copy()})
            return y

        def Step(action, orig=env.step):
            obs, reward, done, info = orig(action)
            s = rec["steps"][-1]
            s["action"], s["reward"], s["done"] = int(action), float(reward), bool(done)
            s["next"] = None if done else ObsId(obs)
            return obs, reward, done, info

        def RunEpisode(fe_, agent_, env_, *a, **k):
            rec["episode"] += 1
            rec["steps"] = []
            first_obs = 0  # every episode starts at home (image 0); checked by the inputs below
            ret = orig_run_episode(fe_, agent_, env_, *a, **k)
            steps = rec["steps"]
            ids = [first_obs] + [s["next"] for s in steps[:-1]]
            for s, i in zip(steps, ids):
                if not np.array_equal(s["in"], inputs[i]):
                    raise RuntimeError("input of a step differs from the table")
            # Per episode: rewards, observation ids and actions as strings (one character
            # each, 'a' + id), and checksums of every neuron's activation and modulation
            # (sum over steps and neurons, neuron i weighted by i + 1).
            weight = np.arange(1, len(steps[0]["o"]) + 1)
            ep = {"r": float(ret[0]), "obs": "".join(chr(97 + i) for i in ids),
                  "act": "".join(str(s["action"]) for s in steps),
                  "y": float(sum(s["y"] for s in steps)),
                  "o": float(sum((weight * s["o"]).sum() for s in steps)),
                  "m": float(sum((weight * s["mod"]).sum() for s in steps)),
                  "dw": float(sum(s["dw"] for s in steps)),
                  "w": float(np.abs(steps[-1]["w"]).sum())}
            rec["episodes"].append(ep)
            key = (rec["trial"], rec["episode"])
            if key in detail_episodes:
                d = {"trial": key[0], "episode": key[1], "y": [s["y"] for s in steps],
                     "o": [s["o"].tolist() for s in steps],
                     "mod": [s["mod"].tolist() for s in steps]}
                if detail_episodes[key]:
                    d["w"] = [s["w"].ravel().tolist() for s in steps]
                rec["detail"].append(d)
            return ret

        agent.reset = Reset
        agent.perform_action = PerformAction
        env.step = Step
        cu.run_episode = RunEpisode
        buffer = cu.ObservationBuffer(TRIALS * EPISODES * 10, (144,))
        np.random.seed(noise_seed)
        cu.evaluate_agents([agent], env, TRIALS, EPISODES, trials_goals, swap_points, fe,
                           torch.device("cpu"), buffer)
        cu.run_episode = orig_run_episode
        del env.step
        fitness = float(agent.get_reward())
        rewards = [e["r"] for e in rec["episodes"]]
        trial_rewards = [float(sum(rewards[t * EPISODES:(t + 1) * EPISODES]))
                         for t in range(TRIALS)]
        print("%-28s fitness %8.3f  trials %s  steps %d" % (
            name, fitness, trial_rewards,
            sum(len(e["act"]) for e in rec["episodes"])), file=sys.stderr)
        return {"name": name, "noise_seed": noise_seed, "fitness": fitness,
                "trial_rewards": trial_rewards, "episodes": rec["episodes"],
                "detail": rec["detail"]}

    result_genomes = []
    s0 = int(swap_points[0])
    for k, (name, agent) in enumerate(genomes):
        g = {"name": name,
             "types": agent.neuron_type_genome.astype(int).tolist(),
             "weights": np.asarray(agent.nn_genome, np.float64).ravel().tolist(),
             "rule": np.asarray(agent.update_rule_genome, np.float64).tolist(),
             "born_weights": np.asarray(agent.nn_phenotype, np.float64).ravel().tolist(),
             "rule_phenotype": np.asarray(agent.update_params_phenotype, np.float64).tolist()}
        g.update(Evaluate(name, agent, 5000 + k, {(0, 0): True, (0, s0 - 1): False,
                                                  (0, s0): True, (TRIALS - 1, EPISODES - 1): False}))
        result_genomes.append(g)

    fixture = {
        "source": "dlpbc/penn-a 1f11e03 (core/agent.py, utils/ctgraph/utils.py, "
                  "envs_config/ctgraph/graph_depth2.json), tools/golden/penna_trace.py",
        "trials": TRIALS, "episodes": EPISODES, "noise": NOISE, "passes": REFRESH,
        "num_inputs": 16,
        "schedule": [{"goals": [LeafIndex(a), LeafIndex(b)], "switch": int(s)}
                     for (a, b), s in zip(trials_goals, swap_points)],
        "observations": {str(k): v.ravel().astype(int).tolist() for k, v in table.items()},
        "latents": {str(k): [float(f) for f in v] for k, v in latents.items()},
        "inputs": {str(k): [float(f) for f in v] for k, v in inputs.items()},
        "genomes": result_genomes,
    }

    def Compact(o):
        """9 significant digits for the trace values (genomes, inputs and latents stay exact)."""
        if isinstance(o, float):
            return float("%.9g" % o)
        if isinstance(o, dict):
            return {k: Compact(v) for k, v in o.items()}
        if isinstance(o, list):
            return [Compact(v) for v in o]
        return o

    with open(out_path, "w") as f:
        for g in fixture["genomes"]:
            g["episodes"], g["detail"] = Compact(g["episodes"]), Compact(g["detail"])
        json.dump(fixture, f, separators=(",", ":"))
        f.write("\n")
    print("wrote %s (%d bytes)" % (out_path, os.path.getsize(out_path)), file=sys.stderr)


if __name__ == "__main__":
    main()
