against: "mask-lc"
agent:
  ppo:
    observation_scale: 1.0
analysis_task: 6
checkpoint_interval: 100
eval_episodes: 10
eval_interval: 20
eval_max_episode_steps: 1000
experiment: "mg10"
kind: "curriculum"
label_dim: 10
method_overrides:
  {}
methods: ["mask-blc", "mask-lc", "mask-ri", "ewc-mh", "ppo", "ste"]
num_workers: 4
reference:
  methods:
    ewc-mh:
      forward_transfer: [-1.09, 0.45]
      total_eval: [933.56, 332.87]
    mask-blc:
      forward_transfer: [0.22, 0.22]
      total_eval: [1388.09, 156.18]
    mask-lc:
      forward_transfer: [-0.19, 0.32]
      total_eval: [1360.8, 151.81]
    mask-ri:
      total_eval: [1362.15, 119.14]
    ppo:
      forward_transfer: [-0.4, 0.41]
      total_eval: [296.85, 52.09]
  source: "thesis Table 5.3 (MG10), mean ± 95% CI over 3 seeds"
resolved_methods:
  ewc-mh:
    ewc_alpha: 0.5
    ewc_lambda: 100.0
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.1
      gae_tau: 0.99
      gamma: 0.99
      gradient_clip: 5.0
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.00015
      num_mini_batches: 64
      observation_scale: 1.0
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
  mask-blc:
    mask_type: "binary"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.1
      gae_tau: 0.99
      gamma: 0.99
      gradient_clip: 5.0
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.00015
      num_mini_batches: 64
      observation_scale: 1.0
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  mask-lc:
    mask_type: "binary"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.1
      gae_tau: 0.99
      gamma: 0.99
      gradient_clip: 5.0
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.00015
      num_mini_batches: 64
      observation_scale: 1.0
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  mask-ri:
    mask_type: "binary"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.1
      gae_tau: 0.99
      gamma: 0.99
      gradient_clip: 5.0
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.00015
      num_mini_batches: 64
      observation_scale: 1.0
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  ppo:
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.1
      gae_tau: 0.99
      gamma: 0.99
      gradient_clip: 5.0
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.00015
      num_mini_batches: 64
      observation_scale: 1.0
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
  ste:
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.1
      gae_tau: 0.99
      gamma: 0.99
      gradient_clip: 5.0
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.00015
      num_mini_batches: 64
      observation_scale: 1.0
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
steps_per_task: 256000
summary: "MG10: Minigrid Simple/Lava crossing worlds, two layouts each (Table 5.3)"
tasks:
  - config:
      fixed_layout_seed: 860
      max_steps: 0
      name: "SimpleCrossingS9N1"
      num_actions: 3
    env: "minigrid"
    label: 0
    name: "SimpleCrossingS9N1-860"
  - config:
      fixed_layout_seed: 861
      max_steps: 0
      name: "SimpleCrossingS9N1"
      num_actions: 3
    env: "minigrid"
    label: 1
    name: "SimpleCrossingS9N1-861"
  - config:
      fixed_layout_seed: 860
      max_steps: 0
      name: "SimpleCrossingS9N2"
      num_actions: 3
    env: "minigrid"
    label: 2
    name: "SimpleCrossingS9N2-860"
  - config:
      fixed_layout_seed: 861
      max_steps: 0
      name: "SimpleCrossingS9N2"
      num_actions: 3
    env: "minigrid"
    label: 3
    name: "SimpleCrossingS9N2-861"
  - config:
      fixed_layout_seed: 860
      max_steps: 0
      name: "SimpleCrossingS9N3"
      num_actions: 3
    env: "minigrid"
    label: 4
    name: "SimpleCrossingS9N3-860"
  - config:
      fixed_layout_seed: 861
      max_steps: 0
      name: "SimpleCrossingS9N3"
      num_actions: 3
    env: "minigrid"
    label: 5
    name: "SimpleCrossingS9N3-861"
  - config:
      fixed_layout_seed: 860
      max_steps: 0
      name: "LavaCrossingS9N1"
      num_actions: 3
    env: "minigrid"
    label: 6
    name: "LavaCrossingS9N1-860"
  - config:
      fixed_layout_seed: 861
      max_steps: 0
      name: "LavaCrossingS9N1"
      num_actions: 3
    env: "minigrid"
    label: 7
    name: "LavaCrossingS9N1-861"
  - config:
      fixed_layout_seed: 860
      max_steps: 0
      name: "LavaCrossingS9N2"
      num_actions: 3
    env: "minigrid"
    label: 8
    name: "LavaCrossingS9N2-860"
  - config:
      fixed_layout_seed: 861
      max_steps: 0
      name: "LavaCrossingS9N2"
      num_actions: 3
    env: "minigrid"
    label: 9
    name: "LavaCrossingS9N2-861"
