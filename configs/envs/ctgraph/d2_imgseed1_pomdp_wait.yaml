# Thesis Ch. 5 (masks): dlpbc/mask-lrl 584f785
# env_configs/ctgraph_env_config/d2_imgseed1_pomdp_wait.json (docs/reference/ctgraph.md §1.7), in
# neuromod's key layout. Wait states all show image 2; decision states and leaves are unique.
# Curricula override `goal` per task.
general_seed: 3
graph_shape:
  depth: 2
  branching_factor: 2
  wait_prob: 0.0
reward:
  high_reward_value: 1.0
  crash_reward_value: 0.0
  stochastic_sampling: false
  reward_std: 0.1
  reward_distribution: needle_in_haystack
  min_static_reward_episodes: 0
  max_static_reward_episodes: 0
observations:
  MDP_decision_s: true
  MDP_wait_s: false
  wait_states: [2, 2]
  decision_states: [3, 5]
  graph_ends: [6, 9]
image_dataset:
  seed: 1
  nr_of_images: 10
  noise_on_images_on_read: 0
  small_rotation_on_read: 1
observation: image
goal: -1
end_on_arrival: false
max_episode_steps: 0
