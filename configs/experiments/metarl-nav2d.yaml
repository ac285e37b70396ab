# Chapter 4 meta-RL on 2D point navigation (thesis §4.6.1, Fig. 4.2a), CAVIA with the reference
# script's settings (dlpbc/nm-metarl e90252a, shell_scripts/train_*.sh): goals drawn from
# U[-0.5, 0.5]², context 5, two hidden layers of 100, 4 neuromodulators per layer (NPN), hard
# gate, 20 tasks × 20 trajectories per iteration, 501 iterations, meta-test of 20 tasks × 40
# trajectories with 4 inner updates every 10 iterations. The reference's MAML runs add
# `--set fast_lr=0.01 --set halve_test_lr=true` to `--algo maml`.
experiment: metarl-nav2d
kind: metarl
summary: "2D navigation meta-RL, SPN vs NPN with CAVIA (Fig. 4.2a)"
methods: [spn, npn]
against: spn
env: nav2d
env_config: nav2d/nav2d.yaml
algorithm: cavia
iterations: 501
meta_batch: 20
batch: 20
fast_lr: 0.5
test_every: 10
test_tasks: 20
test_batch: 40
test_updates: 4
policy: {context_size: 5, hidden_size: 100, num_layers: 2, nm_size: 4, gate: hard}
analysis: {tasks: 10, trajectories: 10}
checkpoint_interval: 1  # every iteration (iterations ≥ 0.5 s; a checkpoint ≈ 50–70 ms, fsynced)
# The thesis shows this experiment as a figure only (no numbers in the text); `neuromod report`
# prints these claims beside the measured table.
reference:
  source: "thesis Fig. 4.2a (CAVIA, 3 seeds; figure only, no numbers given)"
  claims:
    - "SPN and NPN reach comparable meta-test returns after 4 inner updates"
