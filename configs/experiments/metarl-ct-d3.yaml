# Chapter 4 meta-RL on the depth-3 CT-graph (thesis §4.6.1, Fig. 4.6b), CAVIA with the reference
# script's settings (dlpbc/nm-metarl e90252a, shell_scripts/train_*.sh, envs/ctgraph/
# ctgraph_d3.json): context 10, two hidden layers of 300, 16 neuromodulators per layer (NPN),
# hard gate, 40 tasks × 25 trajectories per iteration, 1001 iterations, meta-test of 40 tasks ×
# 40 trajectories with 4 inner updates every 10 iterations. Success = return > 0.
experiment: metarl-ct-d3
kind: metarl
summary: "CT-graph depth-3 meta-RL, SPN vs NPN with CAVIA (Fig. 4.6b)"
methods: [spn, npn]
against: spn
env: ctgraph
env_config: ctgraph/metarl_d3.yaml
algorithm: cavia
iterations: 1001
meta_batch: 40
batch: 25
fast_lr: 0.5
test_every: 10
test_tasks: 40
test_batch: 40
test_updates: 4
policy: {context_size: 10, hidden_size: 300, num_layers: 2, nm_size: 16, gate: hard}
analysis: {tasks: 10, trajectories: 10}
checkpoint_interval: 10
reference:
  source: "thesis Fig. 4.6b (CAVIA, 3 seeds, success rate; figure only, no numbers given)"
  claims:
    - "NPN adapts optimally (success rate near 1 after the inner updates)"
    - "SPN is clearly lower"
