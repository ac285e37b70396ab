adapt_every: 10
cavia:
  algorithm: "cavia"
  analysis:
    tasks: 10
    trajectories: 10
  batch: 20
  checkpoint_interval: 10
  dedup: "auto"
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
  fast_lr: 0.5
  finite_difference_eps: 1e-05
  gamma: 0.95
  halve_test_lr: false
  hvp: "exact"
  iterations: 501
  meta_batch: 20
  mixed_term: "auto"
  policy:
    context_size: 5
    gate: "hard"
    hard_gradient: "zero"
    hidden_size: 200
    nm_size: 4
    num_layers: 2
  tau: 1.0
  test_batch: 2
  test_every: 1000
  test_tasks: 2
  test_updates: 1
  trpo:
    backtrack_ratio: 0.8
    cg_damping: 1e-05
    cg_iterations: 10
    line_search_steps: 15
    max_kl: 0.01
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
eval_every: 10
eval_trials: 8
experiment: "penna-compare-ct-d2"
kind: "penna-compare"
maml:
  algorithm: "maml"
  analysis:
    tasks: 10
    trajectories: 10
  batch: 20
  checkpoint_interval: 10
  dedup: "auto"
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
  fast_lr: 0.01
  finite_difference_eps: 1e-05
  gamma: 0.95
  halve_test_lr: false
  hvp: "exact"
  iterations: 501
  meta_batch: 20
  mixed_term: "auto"
  policy:
    context_size: 0
    gate: "hard"
    hard_gradient: "zero"
    hidden_size: 200
    nm_size: 4
    num_layers: 2
  tau: 1.0
  test_batch: 2
  test_every: 1000
  test_tasks: 2
  test_updates: 1
  trpo:
    backtrack_ratio: 0.8
    cg_damping: 1e-05
    cg_iterations: 10
    line_search_steps: 15
    max_kl: 0.01
methods: ["rl2-extra"]
penna:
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
  experiment: "penna-compare-ct-d2"
  ga:
    crossover_probability: 0.1
    elitism: true
    initial_precision: 10.0
    precision: 180.0
    segment_size: 5
    topology:
      delete_probability: 0.06
      duplicate_probability: 0.02
      insert_probability: 0.04
      modulatory_insert_share: 0.5
  generations: 200
  kind: "penna"
  methods: ["penna"]
  modulatory_neurons: 3
  noise: 0.001
  passes: 5
  plasticity: true
  population: 600
  precision: "float"
  reference: ~
  seed: 1001
  standard_neurons: 3
  stop_after_generations: 0
  summary: ""
  switch_rule: "ctgraph"
  target_fraction: 0.9
  tasks: 2
  train_extractor: true
  trials: 4
reference:
  claims: ["PENN-A near optimal; MAML, CAVIA and observation-only RL² below it (Fig. 3.4)", "RL² with the extra input (reward, done, previous action) near optimal (Fig. 3.5)"]
  source: "Figs. 3.4 and 3.5 (figures only, no numbers given)"
rl2:
  episodes: 800000
  hidden_size: 128
  log_every: 10000
  ppo:
    adam_eps: 1e-05
    clip: 0.2
    entropy_weight: 0.01
    epochs: 4
    gae_lambda: 0.95
    gamma: 0.99
    gradient_clip: 0.5
    learning_rate: 0.001
    minibatches: 2
    value_loss_weight: 0.5
  rollout_steps: 128
  streams: 32
summary: "PENN-A vs MAML, CAVIA, RL² and RL² + extra input on CT-graph depth 2 (Figs. 3.4, 3.5)"
tasks: 2
