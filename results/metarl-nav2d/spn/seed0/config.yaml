config:
  algorithm: "cavia"
  analysis:
    tasks: 10
    trajectories: 10
  batch: 20
  checkpoint_interval: 1
  dedup: "auto"
  env: "nav2d"
  env_config:
    action_limit: 0.1
    goal: [0.25, -0.25]
    goal_high: 0.5
    goal_low: -0.5
    max_episode_steps: 100
    success_distance: 0.01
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
    hidden_size: 100
    nm_size: 4
    num_layers: 2
  tau: 1.0
  test_batch: 40
  test_every: 10
  test_tasks: 20
  test_updates: 4
  trpo:
    backtrack_ratio: 0.8
    cg_damping: 1e-05
    cg_iterations: 10
    line_search_steps: 15
    max_kl: 0.01
experiment: "metarl-nav2d"
num_parameters: 11104
policy: "spn"
seed: 0
