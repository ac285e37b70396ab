# CT8 curriculum (thesis §5.5.1, Table 5.1): the 8 leaves of a depth-3 binary CT-graph learned in
# sequence. Tasks, order and labels as mask-lrl's ctgraph config (reference notes §2.6): task j's
# goal path is j in binary, most significant bit first; label = j.
experiment: ct8
kind: curriculum
summary: "CT8: 8 goal leaves of a depth-3 CT-graph (Table 5.1)"
methods: [mask-blc, mask-lc, mask-ri, ewc-mh, ppo, ste]
against: mask-lc
analysis_task: 3
label_dim: 8
steps_per_task: 102400      # 200 PPO iterations of 4 workers x 128 steps (mask-lrl --max_steps)
num_workers: 4
eval_interval: 10           # iterations between lifelong evaluations of every task
eval_episodes: 10           # greedy episodes per task per evaluation
eval_max_episode_steps: 1000
checkpoint_interval: 50
# The thesis's figures for this table, printed beside the measured ones by `neuromod report`
# as [mean, 95% CI half-width] (✓ marks a measured mean inside the thesis's interval).
reference:
  source: "thesis Table 5.1 (CT8), mean ± 95% CI over 3 seeds"
  methods:
    ppo: {total_eval: [151.00, 8.61], forward_transfer: [0.19, 0.20]}
    ewc-mh: {total_eval: [646.33, 166.67], forward_transfer: [-0.15, 0.22]}
    mask-ri: {total_eval: [699.33, 12.75]}
    mask-lc: {total_eval: [699.33, 9.40], forward_transfer: [0.40, 0.19]}
    mask-blc: {total_eval: [717.33, 2.87], forward_transfer: [0.68, 0.07]}
tasks:
  - {name: "d3:000", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 0}
  - {name: "d3:001", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 1}
  - {name: "d3:010", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 2}, label: 2}
  - {name: "d3:011", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 3}, label: 3}
  - {name: "d3:100", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 4}, label: 4}
  - {name: "d3:101", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 5}, label: 5}
  - {name: "d3:110", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 6}, label: 6}
  - {name: "d3:111", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 7}, label: 7}
