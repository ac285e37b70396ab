against: "mask-lc"
agent:
  {}
analysis_task: 3
checkpoint_interval: 50
eval_episodes: 10
eval_interval: 10
eval_max_episode_steps: 1000
experiment: "ct8-multidepth"
kind: "curriculum"
label_dim: 60
method_overrides:
  {}
methods: ["mask-lc", "mask-blc", "mask-ri", "ewc-mh", "ppo", "ste"]
num_workers: 4
reference:
  methods:
    ewc-mh:
      forward_transfer: [0.11, 0.12]
      total_eval: [530.33, 43.48]
    mask-blc:
      forward_transfer: [0.44, 0.15]
      total_eval: [624.67, 63.83]
    mask-lc:
      forward_transfer: [0.77, 0.08]
      total_eval: [719.33, 1.43]
    mask-ri:
      total_eval: [520.0, 2.48]
    ppo:
      forward_transfer: [0.1, 0.14]
      total_eval: [238.67, 283.86]
  source: "thesis Table 5.6 (CT8 multi-depth), mean ± 95% CI over 3 seeds"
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
      observation_scale: 0.00392156862745098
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
      observation_scale: 0.00392156862745098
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
      observation_scale: 0.00392156862745098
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
      observation_scale: 0.00392156862745098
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
      observation_scale: 0.00392156862745098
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
      observation_scale: 0.00392156862745098
      optimization_epochs: 8
      ppo_ratio_clip: 0.1
      reference_batcher: true
      rmsprop_alpha: 0.99
      rmsprop_eps: 1e-08
      rollout_length: 128
      use_gae: true
      value_loss_weight: 1.0
steps_per_task: 102400
summary: "CT8 multi-depth: 2 leaves each of depth 2..5 CT-graphs (Table 5.6)"
tasks:
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 0
      graph_shape:
        branching_factor: 2
        depth: 2
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 10
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 5]
        graph_ends: [6, 9]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 0
    name: "d2:00"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 1
      graph_shape:
        branching_factor: 2
        depth: 2
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 10
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 5]
        graph_ends: [6, 9]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 1
    name: "d2:01"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 0
      graph_shape:
        branching_factor: 2
        depth: 3
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 18
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 9]
        graph_ends: [10, 17]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 4
    name: "d3:000"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 1
      graph_shape:
        branching_factor: 2
        depth: 3
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 18
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 9]
        graph_ends: [10, 17]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 5
    name: "d3:001"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 0
      graph_shape:
        branching_factor: 2
        depth: 4
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 34
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 17]
        graph_ends: [18, 33]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 12
    name: "d4:0000"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 1
      graph_shape:
        branching_factor: 2
        depth: 4
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 34
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 17]
        graph_ends: [18, 33]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 13
    name: "d4:0001"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 0
      graph_shape:
        branching_factor: 2
        depth: 5
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 66
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 33]
        graph_ends: [34, 65]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 28
    name: "d5:00000"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 1
      graph_shape:
        branching_factor: 2
        depth: 5
        wait_prob: 0.0
      image_dataset:
        noise_on_images_on_read: 0
        nr_of_images: 66
        seed: 1
        small_rotation_on_read: 1
      max_episode_steps: 0
      observation: "image"
      observations:
        MDP_decision_s: true
        MDP_wait_s: false
        decision_states: [3, 33]
        graph_ends: [34, 65]
        wait_states: [2, 2]
      reward:
        crash_reward_value: 0.0
        high_reward_value: 1.0
        max_static_reward_episodes: 0
        min_static_reward_episodes: 0
        reward_distribution: "needle_in_haystack"
        reward_std: 0.1
        stochastic_sampling: false
    env: "ctgraph"
    label: 29
    name: "d5:00001"
