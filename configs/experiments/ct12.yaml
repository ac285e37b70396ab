# CT12 curriculum (thesis §5.5.1, Table 5.2): the 4 leaves of a depth-2 and the 8 leaves of a
# depth-3 CT-graph, interleaved as mask-lrl does (zip_longest), labels by position (notes §2.6).
experiment: ct12
kind: curriculum
summary: "CT12: depth-2 and depth-3 CT-graph leaves interleaved (Table 5.2)"
methods: [mask-blc, mask-lc, mask-ri, ewc-mh, ppo, ste]
against: mask-lc
analysis_task: 11
label_dim: 12
steps_per_task: 102400      # 200 PPO iterations of 4 workers x 128 steps (mask-lrl --max_steps)
num_workers: 4
eval_interval: 10           # iterations between lifelong evaluations of every task
eval_episodes: 10           # greedy episodes per task per evaluation
eval_max_episode_steps: 1000
checkpoint_interval: 50
# The thesis's figures for this table, printed beside the measured ones by `neuromod report`
# as [mean, 95% CI half-width] (✓ marks a measured mean inside the thesis's interval).
reference:
  source: "thesis Table 5.2 (CT12), mean ± 95% CI over 3 seeds"
  methods:
    ppo: {total_eval: [374.00, 39.04], forward_transfer: [-0.10, 0.23]}
    ewc-mh: {total_eval: [1531.33, 45.56], forward_transfer: [-0.14, 0.21]}
    mask-ri: {total_eval: [1533.67, 26.33]}
    mask-lc: {total_eval: [1542.67, 3.79], forward_transfer: [0.49, 0.11]}
    mask-blc: {total_eval: [1557.33, 7.59], forward_transfer: [0.63, 0.07]}
tasks:
  - {name: "d2:00", env: ctgraph, config: ctgraph/d2_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 0}
  - {name: "d3:000", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 1}
  - {name: "d2:01", env: ctgraph, config: ctgraph/d2_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 2}
  - {name: "d3:001", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 3}
  - {name: "d2:10", env: ctgraph, config: ctgraph/d2_imgseed1_pomdp_wait.yaml, set: {goal: 2}, label: 4}
  - {name: "d3:010", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 2}, label: 5}
  - {name: "d2:11", env: ctgraph, config: ctgraph/d2_imgseed1_pomdp_wait.yaml, set: {goal: 3}, label: 6}
  - {name: "d3:011", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 3}, label: 7}
  - {name: "d3:100", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 4}, label: 8}
  - {name: "d3:101", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 5}, label: 9}
  - {name: "d3:110", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 6}, label: 10}
  - {name: "d3:111", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 7}, label: 11}
