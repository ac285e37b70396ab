# PEARL on point-robot, reduced to fit two hours of a 2-core CPU machine (issue 22 §2): the
# pearl-point-robot preset (thesis §4.6.1, Fig. 4.3a; Table 4.3's settings, oyster's
# point-robot-v0.json) with 64-unit policy/Q/V and encoder layers instead of 300 and 200, and
# 100 iterations instead of 500. Everything else is the preset: 40 goals, meta-batch 16 x 256,
# context 100, 1000 gradient steps per iteration, 5 tasks collected per iteration, NM size 4.
# One gradient step at these widths costs ~31 ms of CPU (300/200: ~470 ms), so a policy's run
# takes about an hour on one core.
kind: pearl
experiment: pearl-point-robot-small
preset: point-robot
methods: [spn, npn]
against: spn
iterations: 100
eval_every: 1
checkpoint_every: 1
meta_test_trajectories: 10
pearl:
  net_size: 64
  encoder_size: 64
