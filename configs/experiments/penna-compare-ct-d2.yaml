# Thesis Ch. 3 §3.5.1, Figs. 3.4 and 3.5: PENN-A against MAML, CAVIA and RL² (observation only,
# and with the previous reward, done flag and action as extra input) on the fully aliased
# CT-graph of depth 2 (penna_d2: 5 images, crash −0.4), every method on PENN-A's trials: 100
# episodes, 2 goals, the switch drawn in 35..65. No reference code exists for the baselines; the
# choices (lengths, within-trial adaptation of MAML/CAVIA, PPO for RL²) are in docs/penna.md.
# Lengths are chosen so that the whole comparison of one seed runs in well under an hour on
# 2 cores (BENCHMARKS.md); the thesis's own horizontal axis is the approximate episode count.
experiment: penna-compare-ct-d2
kind: penna-compare
summary: "PENN-A vs MAML, CAVIA, RL² and RL² + extra input on CT-graph depth 2 (Figs. 3.4, 3.5)"
methods: [penna, maml, cavia, rl2, rl2-extra]
env_config: ctgraph/penna_d2.yaml
episodes: 100
tasks: 2
# PENN-A with the reference settings of penna-ct-d2 (population 600, 200 generations, 4 trials).
penna: {generations: 200, population: 600, trials: 4, seed: 1001}
# MAML/CAVIA: the Ch. 4 reference settings for the CT-graph (dlpbc/nm-metarl e90252a: two
# hidden layers of 200, 20 tasks × 20 trajectories, CAVIA context 5 with inner lr 0.5, MAML
# inner lr 0.01), a plain (SPN) policy; the built-in meta-test of systems/metarl is kept small
# (our trial evaluation replaces it).
maml:
  iterations: 501
  meta_batch: 20
  batch: 20
  fast_lr: 0.01
  policy: {context_size: 0, hidden_size: 200, num_layers: 2}
  test_every: 1000
  test_tasks: 2
  test_batch: 2
  test_updates: 1
cavia:
  iterations: 501
  meta_batch: 20
  batch: 20
  fast_lr: 0.5
  policy: {context_size: 5, hidden_size: 200, num_layers: 2}
  test_every: 1000
  test_tasks: 2
  test_batch: 2
  test_updates: 1
eval_every: 10
eval_trials: 8
adapt_every: 10
rl2:
  episodes: 400000
  streams: 32
  rollout_steps: 128
  hidden_size: 128
  log_every: 10000
  ppo: {gamma: 0.99, gae_lambda: 0.95, clip: 0.2, entropy_weight: 0.01, value_loss_weight: 0.5,
        learning_rate: 0.001, epochs: 4, minibatches: 2, gradient_clip: 0.5}
reference:
  source: "Figs. 3.4 and 3.5 (figures only, no numbers given)"
  claims:
    - "PENN-A near optimal; MAML, CAVIA and observation-only RL² below it (Fig. 3.4)"
    - "RL² with the extra input (reward, done, previous action) near optimal (Fig. 3.5)"
