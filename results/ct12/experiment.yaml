against: "mask-lc"
agent:
  {}
analysis_task: 11
checkpoint_interval: 50
eval_episodes: 10
eval_interval: 10
eval_max_episode_steps: 1000
experiment: "ct12"
kind: "curriculum"
label_dim: 12
method_overrides:
  {}
methods: ["mask-blc", "mask-lc", "mask-ri", "ewc-mh", "ppo", "ste"]
num_workers: 4
reference:
  methods:
    ewc-mh:
      forward_transfer: [-0.14, 0.21]
      total_eval: [1531.33, 45.56]
    mask-blc:
      forward_transfer: [0.63, 0.07]
      total_eval: [1557.33, 7.59]
    mask-lc:
      forward_transfer: [0.49, 0.11]
      total_eval: [1542.67, 3.79]
    mask-ri:
      total_eval: [1533.67, 26.33]
    ppo:
      forward_transfer: [-0.1, 0.23]
      total_eval: [374.0, 39.04]
  source: "thesis Table 5.2 (CT12), mean ± 95% CI over 3 seeds"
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
summary: "CT12: depth-2 and depth-3 CT-graph leaves interleaved (Table 5.2)"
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
    label: 1
    name: "d3:000"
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
    label: 2
    name: "d2:01"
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
    label: 3
    name: "d3:001"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 2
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
    label: 4
    name: "d2:10"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 2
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
    name: "d3:010"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 3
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
    label: 6
    name: "d2:11"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 3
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
    label: 7
    name: "d3:011"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 4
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
    label: 8
    name: "d3:100"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 5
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
    label: 9
    name: "d3:101"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 6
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
    label: 10
    name: "d3:110"
  - config:
      end_on_arrival: false
      general_seed: 3
      goal: 7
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
    label: 11
    name: "d3:111"
