# PEARL on cheetah-vel with the standard (spn) and the neuromodulated (npn) actor: thesis §4.6.1,
# Fig. 4.3c (three seeds), with Table 4.3's settings (the preset; NM size 32). The PEARL options
# not listed here are the preset's: oyster's configs/default.py plus the reference JSON config of
# this environment (katerakelly/oyster 44e20fd; dlpbc/nm-metarl e90252a nm_oyster/configs/).
# Override any of them under 'pearl:' (e.g. --set pearl.num_train_steps_per_itr=100) and shorten
# a run with --iterations N.
kind: pearl
experiment: pearl-cheetah-vel
preset: cheetah-vel
methods: [spn, npn]
against: spn
iterations: 500
eval_every: 1
checkpoint_every: 1
# sim_policy.py's meta-test: trajectories per test task with the context accumulated (the
# reference script test.sh runs 200; 10 keeps the accumulated-context inference affordable).
meta_test_trajectories: 10
pearl: {}
