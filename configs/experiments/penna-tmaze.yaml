# PENN-A in the first-person RGB double T-maze (thesis §3.6, Fig. 3.9), neuromod's ray-cast
# stand-in for the Malmo Minecraft maze (envs/tmaze): the authors' paper command (dlpbc/penn-a
# 1f11e03, README: train_mcaltenv.py -g 400 -p 800 -e 50 -t 8), 3 tasks per trial (two switches,
# segment rule), 8 latent inputs, 2 standard + 2 modulatory neurons, 3 passes, and the conv
# autoencoder of Table 3.2 trained with RMSprop (lr 5e-4) on BCE, buffer population x episodes.
# Run seed k evolves with seed 1805 + k (1805: the reference's default).
experiment: penna-tmaze
kind: penna
summary: "PENN-A, first-person RGB double T-maze (Fig. 3.9)"
methods: [penna]
env: tmaze
env_config: tmaze/penna.yaml
seed: 1805
generations: 400
population: 800
trials: 8
episodes: 50
tasks: 3
switch_rule: segments         # switch k uniform in [k*seg - m, k*seg + m], seg = episodes/3
standard_neurons: 2
modulatory_neurons: 2
passes: 3
noise: 0.001
plasticity: true
ga:
  segment_size: 5
  crossover_probability: 0.1
  elitism: true
  precision: 180
  initial_precision: 10
  topology: {insert_probability: 0.04, modulatory_insert_share: 0.5, duplicate_probability: 0.02, delete_probability: 0.06}
autoencoder: {kind: conv, learning_rate: 0.0005, epochs: 20, batches_per_epoch: 128, batch_size: 32}
buffer_factor: 1
checkpoint_interval: 1
target_fraction: 0.9
reference:
  source: "thesis §3.6, Fig. 3.9 (Malmo Minecraft double T-maze; here a ray-cast stand-in)"
  result: "PENN-A performs optimally with a high average reward score"
