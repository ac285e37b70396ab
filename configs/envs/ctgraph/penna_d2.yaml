# Thesis Ch. 3 (PENN-A): dlpbc/penn-a 1f11e03 envs_config/ctgraph/graph_depth2.json
# (docs/reference/ctgraph.md §3). Fully aliased POMDP: 5 images (0 home, 1 crash, 2 every wait, 3
# every decision, 4 every leaf), both MDP flags off, crash -0.4, image seed 1. No general_seed is
# recorded for it (it only sets the default goal, which the PENN-A experiments override); 3 is kept.
general_seed: 3
graph_shape:
  depth: 2
  branching_factor: 2
  wait_prob: 0.0
reward:
  high_reward_value: 1.0
  crash_reward_value: -0.4
  stochastic_sampling: false
  reward_std: 0.1
  reward_distribution: needle_in_haystack
  min_static_reward_episodes: 0
  max_static_reward_episodes: 0
observations:
  MDP_decision_s: false
  MDP_wait_s: false
  wait_states: [2, 2]
  decision_states: [3, 3]
  graph_ends: [4, 4]
image_dataset:
  seed: 1
  nr_of_images: 5
  noise_on_images_on_read: 0
  small_rotation_on_read: 1
observation: image
goal: -1
end_on_arrival: false
max_episode_steps: 0
