against: "mask-lc"
agent:
  continuous:
    activation: "tanh"
    eval_actions: "sample"
    hidden_sizes: [128, 128]
    log_std: "head"
    log_std_max: 0.4055
    log_std_min: -0.6931
    normalize_observations: true
    normalize_rewards: true
    reference_adam_drift: true
  ppo:
    entropy_weight: 0.005
    gae_tau: 0.97
    gamma: 0.99
    gradient_clip: 5
    learning_rate: 0.0005
    num_mini_batches: 160
    observation_scale: 1.0
    optimization_epochs: 16
    ppo_ratio_clip: 0.2
    reference_batcher: true
    rollout_length: 5120
    use_gae: true
analysis_task: -1
checkpoint_interval: 20
eval_episodes: 10
eval_interval: 4
eval_max_episode_steps: 200
experiment: "cheetah-curriculum"
kind: "curriculum"
label_dim: 5
method_overrides:
  ewc-mh:
    ewc_alpha: 0.75
    ewc_lambda: 10000
  mask-blc:
    mask_type: "continuous"
  mask-lc:
    mask_type: "continuous"
methods: ["mask-ri-d", "mask-ri-c", "mask-lc", "mask-blc", "ste", "ppo", "ewc-mh"]
num_workers: 1
reference: ~
resolved_methods:
  ewc-mh:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    ewc_alpha: 0.75
    ewc_lambda: 10000
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
  mask-blc:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    mask_type: "continuous"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  mask-lc:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    mask_type: "continuous"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  mask-ri-c:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    mask_type: "continuous"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  mask-ri-d:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    mask_type: "binary"
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
    strict_threshold: false
  ppo:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
  ste:
    continuous:
      activation: "tanh"
      eval_actions: "sample"
      hidden_sizes: [128, 128]
      log_std: "head"
      log_std_max: 0.4055
      log_std_min: -0.6931
      normalize_observations: true
      normalize_rewards: true
      reference_adam_drift: true
    ppo:
      bootstrap_on_truncation: false
      entropy_weight: 0.005
      gae_tau: 0.97
      gamma: 0.99
      gradient_clip: 5
      hidden_sizes: [200, 200, 200]
      learning_rate: 0.0005
      num_mini_batches: 160
      observation_scale: 1.0
      optimization_epochs: 16
      ppo_ratio_clip: 0.2
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 5120
      use_gae: true
      value_loss_weight: 1.0
steps_per_task: 102400
summary: "Half-Cheetah: 5 direction/velocity tasks, Gaussian PPO with CW10 settings"
tasks:
  - config:
      ctrl_cost_weight: 0.05
      direction: 1.0
      frame_skip: 5
      max_episode_steps: 200
      model_file: ""
      reset_noise: 0.1
      task_index: -1
      task_set: "cavia"
    env: "cheetah-dir"
    label: 0
    name: "forward"
  - config:
      ctrl_cost_weight: 0.05
      direction: -1.0
      frame_skip: 5
      max_episode_steps: 200
      model_file: ""
      reset_noise: 0.1
      task_index: -1
      task_set: "cavia"
    env: "cheetah-dir"
    label: 1
    name: "backward"
  - config:
      ctrl_cost_weight: 0.05
      frame_skip: 5
      max_episode_steps: 200
      model_file: ""
      pearl_num_tasks: 130
      pearl_num_train_tasks: 100
      pearl_task_seed: 1337
      pearl_velocity_high: 3.0
      reset_noise: 0.1
      task_index: -1
      task_set: "cavia"
      velocity: 1.0
      velocity_high: 2.0
      velocity_low: 0.0
    env: "cheetah-vel"
    label: 2
    name: "vel-1.0"
  - config:
      ctrl_cost_weight: 0.05
      frame_skip: 5
      max_episode_steps: 200
      model_file: ""
      pearl_num_tasks: 130
      pearl_num_train_tasks: 100
      pearl_task_seed: 1337
      pearl_velocity_high: 3.0
      reset_noise: 0.1
      task_index: -1
      task_set: "cavia"
      velocity: 2.0
      velocity_high: 2.0
      velocity_low: 0.0
    env: "cheetah-vel"
    label: 3
    name: "vel-2.0"
  - config:
      ctrl_cost_weight: 0.05
      frame_skip: 5
      max_episode_steps: 200
      model_file: ""
      pearl_num_tasks: 130
      pearl_num_train_tasks: 100
      pearl_task_seed: 1337
      pearl_velocity_high: 3.0
      reset_noise: 0.1
      task_index: -1
      task_set: "cavia"
      velocity: 0.5
      velocity_high: 2.0
      velocity_low: 0.0
    env: "cheetah-vel"
    label: 4
    name: "vel-0.5"
