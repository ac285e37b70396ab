# Thesis Ch. 3 (PENN-A) double T-maze, the Malmo Minecraft stand-in: the geometry, rewards and
# turn limit of the reference's grid replica (dlpbc/penn-a 1f11e03,
# mcaltenv/minecraft_maze_alt.py): crash -0.4, goal 1, at most 7 turns, a turn followed by a
# forward step; 32x32 RGB first-person views.
goal: 0
goal_reward: 1.0
crash_reward: -0.4
max_turns: 7
auto_forward: true
image_size: 32
field_of_view: 70.0
max_episode_steps: 0
