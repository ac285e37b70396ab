# Chapter 4 meta-RL on the depth-4 CT-graph (thesis §4.6.1, Fig. 4.6c; control experiments
# §4.6.3, Fig. 4.13), CAVIA with the reference script's settings (dlpbc/nm-metarl e90252a,
# shell_scripts/train_*.sh, envs/ctgraph/ctgraph_d4.json): context 20, two hidden
# layers of 600, 32 neuromodulators per layer (NPN), hard gate, 20 tasks × 60 trajectories per
# iteration, 1501 iterations, meta-test of 20 tasks × 100 trajectories with 4 inner updates every
# 10 iterations. spn-wide and spn-deep are the SPN controls sized to the NPN's parameter count
# (the reference's "larger model" script uses hidden 647). Success = return > 0.
experiment: metarl-ct-d4
kind: metarl
summary: "CT-graph depth-4 meta-RL, SPN vs NPN and the size-matched SPN controls (Figs. 4.6c, 4.13)"
methods: [spn, npn, spn-wide, spn-deep]
against: spn
env: ctgraph
env_config: ctgraph/metarl_d4.yaml
algorithm: cavia
iterations: 1501
meta_batch: 20
batch: 60
fast_lr: 0.5
test_every: 10
test_tasks: 20
test_batch: 100
test_updates: 4
policy: {context_size: 20, hidden_size: 600, num_layers: 2, nm_size: 32, gate: hard}
analysis: {tasks: 10, trajectories: 10}
checkpoint_interval: 1  # every iteration (iterations ≥ 0.5 s; a checkpoint ≈ 50–70 ms, fsynced)
reference:
  source: "thesis Figs. 4.6c and 4.13 (CAVIA, 3 seeds, success rate; figures only, no numbers given)"
  claims:
    - "NPN adapts optimally (success rate near 1 after the inner updates)"
    - "SPN is clearly lower"
    - "the size-matched SPN controls (larger width, larger depth) stay below the NPN"
