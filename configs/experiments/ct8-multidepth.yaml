# CT8 multi-depth curriculum (thesis §5.5.1, Table 5.6): two leaves each of depth-2, 3, 4 and 5
# CT-graphs. mask-lrl concatenates the d2..d5 task lists (4+8+16+32 = 60 labels) and keeps
# positions 0,1,4,5,12,13,28,29 (notes §2.6); labels keep those positions.
experiment: ct8-multidepth
kind: curriculum
summary: "CT8 multi-depth: 2 leaves each of depth 2..5 CT-graphs (Table 5.6)"
methods: [mask-lc, mask-blc, mask-ri, ewc-mh, ppo, ste]
against: mask-lc
analysis_task: 3
label_dim: 60
steps_per_task: 102400      # 200 PPO iterations of 4 workers x 128 steps (mask-lrl --max_steps)
num_workers: 4
eval_interval: 10           # iterations between lifelong evaluations of every task
eval_episodes: 10           # greedy episodes per task per evaluation
eval_max_episode_steps: 1000
checkpoint_interval: 50
# The thesis's figures for this table, printed beside the measured ones by `neuromod report`
# as [mean, 95% CI half-width] (✓ marks a measured mean inside the thesis's interval).
reference:
  source: "thesis Table 5.6 (CT8 multi-depth), mean ± 95% CI over 3 seeds"
  methods:
    ppo: {total_eval: [238.67, 283.86], forward_transfer: [0.10, 0.14]}
    ewc-mh: {total_eval: [530.33, 43.48], forward_transfer: [0.11, 0.12]}
    mask-ri: {total_eval: [520.00, 2.48]}
    mask-lc: {total_eval: [719.33, 1.43], forward_transfer: [0.77, 0.08]}
    mask-blc: {total_eval: [624.67, 63.83], forward_transfer: [0.44, 0.15]}
tasks:
  - {name: "d2:00", env: ctgraph, config: ctgraph/d2_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 0}
  - {name: "d2:01", env: ctgraph, config: ctgraph/d2_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 1}
  - {name: "d3:000", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 4}
  - {name: "d3:001", env: ctgraph, config: ctgraph/d3_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 5}
  - {name: "d4:0000", env: ctgraph, config: ctgraph/d4_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 12}
  - {name: "d4:0001", env: ctgraph, config: ctgraph/d4_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 13}
  - {name: "d5:00000", env: ctgraph, config: ctgraph/d5_imgseed1_pomdp_wait.yaml, set: {goal: 0}, label: 28}
  - {name: "d5:00001", env: ctgraph, config: ctgraph/d5_imgseed1_pomdp_wait.yaml, set: {goal: 1}, label: 29}
