# MG10 curriculum (thesis §5.5.2, §5.9.4, Table 5.3): five Minigrid crossing worlds, two fixed
# layouts each (seeds 860 and 861), three actions (left, right, forward), in the order of thesis
# Fig. 5.12. PPO hyper-parameters of Table 5.14 (256,000 steps = 500 iterations per task,
# evaluation every 20 iterations); labels = position. The 7x7x3 object/colour/state indices (0-10)
# enter the network unscaled, as DeepRL's default `RescaleNormalizer(1)` leaves them (the CT-graph
# runs scale pixels by 1/255): scaled by 1/255 the inputs are ~0.01 and PPO learns only the
# easiest layouts (measured: a single-task expert learned 0 of 3 hard tasks, unscaled 3 of 3).
experiment: mg10
kind: curriculum
summary: "MG10: Minigrid Simple/Lava crossing worlds, two layouts each (Table 5.3)"
methods: [mask-blc, mask-lc, mask-ri, ewc-mh, ppo, ste]
against: mask-lc
label_dim: 10
steps_per_task: 256000
num_workers: 4
eval_interval: 20
eval_episodes: 10
eval_max_episode_steps: 1000
checkpoint_interval: 100
# Fig. 5.8: the policy task 7 (the first lava world) starts from, along its shortest path.
analysis_task: 6
agent: {ppo: {observation_scale: 1.0}}
# The thesis's figures for this table, printed beside the measured ones by `neuromod report`
# as [mean, 95% CI half-width] (✓ marks a measured mean inside the thesis's interval).
reference:
  source: "thesis Table 5.3 (MG10), mean ± 95% CI over 3 seeds"
  methods:
    ppo: {total_eval: [296.85, 52.09], forward_transfer: [-0.40, 0.41]}
    ewc-mh: {total_eval: [933.56, 332.87], forward_transfer: [-1.09, 0.45]}
    mask-ri: {total_eval: [1362.15, 119.14]}
    mask-lc: {total_eval: [1360.80, 151.81], forward_transfer: [-0.19, 0.32]}
    mask-blc: {total_eval: [1388.09, 156.18], forward_transfer: [0.22, 0.22]}
tasks:
  - {name: "SimpleCrossingS9N1-860", env: minigrid, config: {name: SimpleCrossingS9N1, num_actions: 3, fixed_layout_seed: 860}, label: 0}
  - {name: "SimpleCrossingS9N1-861", env: minigrid, config: {name: SimpleCrossingS9N1, num_actions: 3, fixed_layout_seed: 861}, label: 1}
  - {name: "SimpleCrossingS9N2-860", env: minigrid, config: {name: SimpleCrossingS9N2, num_actions: 3, fixed_layout_seed: 860}, label: 2}
  - {name: "SimpleCrossingS9N2-861", env: minigrid, config: {name: SimpleCrossingS9N2, num_actions: 3, fixed_layout_seed: 861}, label: 3}
  - {name: "SimpleCrossingS9N3-860", env: minigrid, config: {name: SimpleCrossingS9N3, num_actions: 3, fixed_layout_seed: 860}, label: 4}
  - {name: "SimpleCrossingS9N3-861", env: minigrid, config: {name: SimpleCrossingS9N3, num_actions: 3, fixed_layout_seed: 861}, label: 5}
  - {name: "LavaCrossingS9N1-860", env: minigrid, config: {name: LavaCrossingS9N1, num_actions: 3, fixed_layout_seed: 860}, label: 6}
  - {name: "LavaCrossingS9N1-861", env: minigrid, config: {name: LavaCrossingS9N1, num_actions: 3, fixed_layout_seed: 861}, label: 7}
  - {name: "LavaCrossingS9N2-860", env: minigrid, config: {name: LavaCrossingS9N2, num_actions: 3, fixed_layout_seed: 860}, label: 8}
  - {name: "LavaCrossingS9N2-861", env: minigrid, config: {name: LavaCrossingS9N2, num_actions: 3, fixed_layout_seed: 861}, label: 9}
