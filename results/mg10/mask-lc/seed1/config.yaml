eval_episodes: 10
eval_interval: 20
experiment: "mg10"
label_dim: 10
method: "mask-lc"
method_config:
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
num_workers: 4
seed: 1
steps_per_task: 256000
