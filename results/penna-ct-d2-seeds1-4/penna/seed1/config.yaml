autoencoder:
  batch_size: 32
  batches_per_epoch: 128
  deduplicate_batches: true
  epochs: 20
  fused: true
  kind: "fc"
  learning_rate: 0.001
  momentum: 0.9
buffer_factor: 10
checkpoint_interval: 1
env: "ctgraph"
env_config:
  end_on_arrival: false
  general_seed: 3
  goal: -1
  graph_shape:
    branching_factor: 2
    depth: 2
    wait_prob: 0.0
  image_dataset:
    noise_on_images_on_read: 0
    nr_of_images: 5
    seed: 1
    small_rotation_on_read: 1
  max_episode_steps: 0
  observation: "image"
  observations:
    MDP_decision_s: false
    MDP_wait_s: false
    decision_states: [3, 3]
    graph_ends: [4, 4]
    wait_states: [2, 2]
  reward:
    crash_reward_value: -0.4
    high_reward_value: 1.0
    max_static_reward_episodes: 0
    min_static_reward_episodes: 0
    reward_distribution: "needle_in_haystack"
    reward_std: 0.1
    stochastic_sampling: false
episodes: 100
evolution_seed: 1002
experiment: "penna-ct-d2"
ga:
  crossover_probability: 0.1
  elitism: true
  initial_precision: 10.0
  precision: 180.0
  segment_size: 5
generations: 200
kind: "penna"
methods: ["penna"]
modulatory_neurons: 3
noise: 0.001
passes: 5
plasticity: true
population: 600
precision: "float"
reference:
  result: "PENN-A performs optimally (its curve reaches the optimum); MAML, CAVIA and observation-only RL2 stay below it"
  source: "thesis §3.5.1, Fig. 3.4 (CT-graph depth 2)"
run_seed: 1
seed: 1001
standard_neurons: 3
stop_after_generations: 0
summary: "PENN-A, CT-graph depth 2, fully aliased (Fig. 3.4)"
switch_rule: "ctgraph"
target_fraction: 0.9
tasks: 2
train_extractor: true
trials: 4
