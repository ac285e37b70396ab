# 2D navigation as CAVIA/MAML run it (cavia rl/envs/navigation.py): start at the origin, velocity
# actions clipped to ±0.1, reward −distance to the goal, done within 0.01, 100-step time limit.
# The goal is the task; meta-RL draws it from U[goal_low, goal_high]².
goal: [0.25, -0.25]
action_limit: 0.1
success_distance: 0.01
max_episode_steps: 100
goal_low: -0.5
goal_high: 0.5
