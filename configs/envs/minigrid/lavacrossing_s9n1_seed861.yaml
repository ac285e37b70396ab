# MG10 task: Minigrid LavaCrossingS9N1 with the layout of seed 861 (thesis §5.5.2, §5.9.4: five
# Crossing worlds x seeds 860/861, 7x7x3 grid-encoding observation, 3 actions left/right/forward,
# goal reward 1 - 0.9 * steps / max_steps, max_steps = 4 * 9^2 = 324).
# fixed_layout_seed makes every reset rebuild this seed's layout: that of Farama Minigrid's
# gymnasium.make("MiniGrid-LavaCrossingS9N1-v0").reset(seed=861)
# (numpy's SeedSequence/PCG64 re-implemented bit for bit; checked against numpy 1.24).
# Use: neuromod env minigrid --config configs/envs/minigrid/lavacrossing_s9n1_seed861.yaml
name: LavaCrossingS9N1
num_actions: 3
fixed_layout_seed: 861
max_steps: 0
