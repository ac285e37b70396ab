config:
  algorithm: "cavia"
  analysis:
    tasks: 10
    trajectories: 10
  batch: 60
  checkpoint_interval: 1
  dedup: "auto"
  env: "ctgraph"
  env_config:
    end_on_arrival: false
    general_seed: 2
    goal: -1
    graph_shape:
      branching_factor: 2
      depth: 4
      wait_prob: 0.0
    image_dataset:
      noise_on_images_on_read: 0
      nr_of_images: 64
      seed: 1
      small_rotation_on_read: 1
    max_episode_steps: 0
    observation: "onehot"
    observations:
      MDP_decision_s: true
      MDP_wait_s: true
      decision_states: [33, 47]
      graph_ends: [48, 63]
      wait_states: [2, 32]
    reward:
      crash_reward_value: -0.01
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
  iterations: 1501
  meta_batch: 20
  mixed_term: "auto"
  policy:
    context_size: 20
    gate: "hard"
    hard_gradient: "zero"
    hidden_size: 600
    nm_size: 32
    num_layers: 2
  tau: 1.0
  test_batch: 100
  test_every: 10
  test_tasks: 20
  test_updates: 4
  trpo:
    backtrack_ratio: 0.8
    cg_damping: 1e-05
    cg_iterations: 10
    line_search_steps: 15
    max_kl: 0.01
experiment: "metarl-ct-d4"
num_parameters: 476842
policy: "spn-wide"
seed: 1
