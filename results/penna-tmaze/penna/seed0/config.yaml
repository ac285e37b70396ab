autoencoder:
  batch_size: 32
  batches_per_epoch: 128
  deduplicate_batches: true
  epochs: 20
  fused: true
  kind: "conv"
  learning_rate: 0.0005
  momentum: 0.9
buffer_factor: 1
checkpoint_interval: 1
env: "tmaze"
env_config:
  auto_forward: true
  crash_reward: -0.4
  field_of_view: 70.0
  goal: 0
  goal_reward: 1.0
  image_size: 32
  max_episode_steps: 0
  max_turns: 7
episodes: 50
evolution_seed: 1805
experiment: "penna-tmaze"
ga:
  crossover_probability: 0.1
  elitism: true
  initial_precision: 10.0
  precision: 180.0
  segment_size: 5
generations: 400
kind: "penna"
methods: ["penna"]
modulatory_neurons: 2
noise: 0.001
passes: 3
plasticity: true
population: 800
precision: "float"
reference:
  result: "PENN-A performs optimally with a high average reward score"
  source: "thesis §3.6, Fig. 3.9 (Malmo Minecraft double T-maze; here a ray-cast stand-in)"
run_seed: 0
seed: 1805
standard_neurons: 2
stop_after_generations: 0
summary: "PENN-A, first-person RGB double T-maze (Fig. 3.9)"
switch_rule: "segments"
target_fraction: 0.9
tasks: 3
train_extractor: true
trials: 8
