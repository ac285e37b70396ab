eval_episodes: 10
eval_interval: 4
experiment: "cheetah-curriculum"
label_dim: 5
method: "ppo"
method_config:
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
num_workers: 1
seed: 0
steps_per_task: 102400
