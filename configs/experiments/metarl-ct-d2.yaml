# Chapter 4 meta-RL on the depth-2 CT-graph (thesis §4.6.1, Fig. 4.6a), CAVIA with the reference
# script's settings (dlpbc/nm-metarl e90252a, shell_scripts/train_*.sh, envs/ctgraph/
# ctgraph.json): every goal leaf is a task, context 5, two hidden layers of 200, 8
# neuromodulators per layer (NPN), hard gate, 20 tasks × 20 trajectories per iteration, 501
# iterations, meta-test of 20 tasks × 40 trajectories with 4 inner updates every 10 iterations.
# Success = return > 0 (the reference computes no CT-graph success rate). The reference's MAML
# run is `--algo maml --set fast_lr=0.01 --set halve_test_lr=true`.
experiment: metarl-ct-d2
kind: metarl
summary: "CT-graph depth-2 meta-RL, SPN vs NPN with CAVIA (Fig. 4.6a)"
methods: [spn, npn]
against: spn
env: ctgraph
env_config: ctgraph/metarl_d2.yaml
algorithm: cavia
iterations: 501
meta_batch: 20
batch: 20
fast_lr: 0.5
test_every: 10
test_tasks: 20
test_batch: 40
test_updates: 4
policy: {context_size: 5, hidden_size: 200, num_layers: 2, nm_size: 8, gate: hard}
analysis: {tasks: 10, trajectories: 10}
checkpoint_interval: 10
reference:
  source: "thesis Fig. 4.6a (CAVIA, 3 seeds, success rate; figure only, no numbers given)"
  claims:
    - "NPN adapts optimally (success rate near 1 after the inner updates)"
    - "SPN is significantly lower"
