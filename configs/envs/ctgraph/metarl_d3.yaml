# Thesis Ch. 4 (neuromodulated meta-RL): dlpbc/nm-metarl e90252a
# nm_cavia/rl/envs/ctgraph/ctgraph_d3.json (docs/reference/ctgraph.md §2): 1D one-hot observations
# (nr_of_images + 1 values), full MDP, crash -0.01, general_seed 2. Meta-RL tasks override `goal`.
general_seed: 2
graph_shape:
  depth: 3
  branching_factor: 2
  wait_prob: 0.0
reward:
  high_reward_value: 1.0
  crash_reward_value: -0.01
  stochastic_sampling: false
  reward_std: 0.1
  reward_distribution: needle_in_haystack
  min_static_reward_episodes: 0
  max_static_reward_episodes: 0
observations:
  MDP_decision_s: true
  MDP_wait_s: true
  wait_states: [2, 16]
  decision_states: [17, 23]
  graph_ends: [24, 31]
image_dataset:
  seed: 1
  nr_of_images: 32
  noise_on_images_on_read: 0
  small_rotation_on_read: 1
observation: onehot
goal: -1
end_on_arrival: false
max_episode_steps: 0
