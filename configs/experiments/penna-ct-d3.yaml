# PENN-A on the fully aliased depth-3 CT-graph (thesis §3.5.1, Fig. 3.6): the authors' paper
# command (dlpbc/penn-a 1f11e03, README: train_ctgraph.py -g 200 -p 800 -e 100, 4 trials), the
# network of `args.agent` (16 latent inputs, 3 standard + 3 modulatory neurons, 5 passes, noise
# 0.001) and the FC autoencoder of Table 3.1 trained with SGD + momentum on MSE every generation.
# Run seed k evolves with seed 1001 + k (1001: the reference's default).
experiment: penna-ct-d3
kind: penna
summary: "PENN-A, CT-graph depth 3, fully aliased (Fig. 3.6)"
methods: [penna]
env: ctgraph
env_config: ctgraph/penna_d3.yaml
seed: 1001
generations: 200
population: 800
trials: 4
episodes: 100
tasks: 2
switch_rule: ctgraph          # the goal changes once, at an episode uniform in 35..65
standard_neurons: 3
modulatory_neurons: 3
passes: 5
noise: 0.001
plasticity: true
ga:
  segment_size: 5
  crossover_probability: 0.1
  elitism: true
  precision: 180
  initial_precision: 10
  topology: {insert_probability: 0.04, modulatory_insert_share: 0.5, duplicate_probability: 0.02, delete_probability: 0.06}
autoencoder: {kind: fc, learning_rate: 0.001, momentum: 0.9, epochs: 20, batches_per_epoch: 128, batch_size: 32}
buffer_factor: 10             # observation buffer: population x episodes x 10
checkpoint_interval: 1
target_fraction: 0.9          # the issue's target: best >= 0.9 x optimal fitness
# The thesis gives this result as a curve (Fig. 3.6), not as numbers; its statement:
reference:
  source: "thesis §3.5.1, Fig. 3.6 (CT-graph depth 3)"
  result: "PENN-A performs optimally in the depth-3 CT-graph too (only PENN-A is run)"
