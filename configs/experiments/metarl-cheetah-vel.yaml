# Chapter 4 meta-RL on the MuJoCo Half-Cheetah velocity task (thesis §4.6.1, Fig. 4.2b-c),
# CAVIA with the reference script's settings (dlpbc/nm-metarl e90252a, shell_scripts/train_*.sh;
# Table 4.1): context 50, two hidden layers of 200, 32 neuromodulators per layer (NPN), soft
# gate, inner learning rate 10, 40 tasks × 20 trajectories of 200 steps per iteration, 501
# iterations, meta-test of 40 tasks × 40 trajectories with 4 inner updates every 10 iterations.
# Needs a MuJoCo build.
# Shorten with --iterations N (one iteration is 320,000 environment steps plus TRPO).
experiment: metarl-cheetah-vel
kind: metarl
summary: "Half-Cheetah velocity meta-RL, SPN vs NPN with CAVIA (Fig. 4.2b-c)"
methods: [spn, npn]
against: spn
env: cheetah-vel
# The environment as CAVIA runs it (cavia 91f093a rl/envs/mujoco/half_cheetah.py on gym 0.10.5's
# HalfCheetahEnv): 5 physics steps of 0.01 s per action, reset noise 0.1, reward
# −|v − v*| − 0.05‖a‖², 200-step time limit, never terminated; the target v* is the task, drawn from
# U[velocity_low, velocity_high] = U[0, 2] (PEARL's U[0, 3] list is the pearl-cheetah-vel preset).
env_config:
  model_file: ""
  frame_skip: 5
  reset_noise: 0.1
  ctrl_cost_weight: 0.05
  max_episode_steps: 200
  task_set: cavia
  task_index: -1
  velocity: 0
  velocity_low: 0
  velocity_high: 2
algorithm: cavia
iterations: 501
meta_batch: 40
batch: 20
fast_lr: 10.0
test_every: 10
test_tasks: 40
test_batch: 40
test_updates: 4
policy: {context_size: 50, hidden_size: 200, num_layers: 2, nm_size: 32, gate: soft}
analysis: {tasks: 10, trajectories: 10}
checkpoint_interval: 1  # every iteration (iterations ≥ 0.5 s; a checkpoint ≈ 50–70 ms, fsynced)
reference:
  source: "thesis Fig. 4.2b-c and Fig. 4.19 (CAVIA, 3 seeds; figure only, no numbers given)"
  claims:
    - "SPN and NPN reach a comparable level of meta-test return (§4.6.1)"
    - "both policies learn dissimilar representations between tasks (CKA, Fig. 4.19)"
