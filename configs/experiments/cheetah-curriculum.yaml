# A continuous-action lifelong curriculum that runs here on real physics (thesis §5.5.3 asks
# whether continuous masks beat binary masks on continuous control; CW10 needs Meta-World, see
# examples/python/continual_world.py). Five MuJoCo Half-Cheetah tasks (the Chapter 4 model:
# 20 observations, 6 actions in [-1, 1], 200-step episodes): run forwards, run backwards
# (r = ±v − 0.05‖a‖²), and run at 1.0, 2.0 and 0.5 m/s (r = −|v − v*| − 0.05‖a‖²), labels by
# position. Needs a MuJoCo build.
#
# Learner: the CW10 settings of thesis Table 5.14 / §5.9.3 and the reference script
# (dlpbc/mask-lrl 584f785 train_continualworld.py): Gaussian PPO, Adam lr 5e-4, discount 0.99,
# GAE 0.97, entropy 0.005, ratio clip 0.2, gradient clip 5, one worker × 5120 steps per
# iteration, 16 epochs of 160 minibatches (32 samples; the reference Batcher runs one effective
# epoch), tanh actor and critic bodies 128-128 (Table 5.17), running observation/reward
# normalisation. Masks: Mask RI_D (binary), RI_C, LC and BLC (continuous, as the CW10 runs). EWC_MH:
# λ = 1e4, α = 0.75 (thesis §5.9.2). Budget: 102,400 steps per task (20 iterations; CW10 used
# 10.24M) with an evaluation every 4 iterations — raise it with --steps-per-task (a multiple of
# 5120); `neuromod report` gives the CT8-style table (total evaluation, forward transfer against
# the `ste` experts).
experiment: cheetah-curriculum
kind: curriculum
summary: "Half-Cheetah: 5 direction/velocity tasks, Gaussian PPO with CW10 settings"
methods: [mask-ri-d, mask-ri-c, mask-lc, mask-blc, ewc-mh, ppo, ste]
against: mask-lc
label_dim: 5
steps_per_task: 102400
num_workers: 1
eval_interval: 4
eval_episodes: 10
eval_max_episode_steps: 200
checkpoint_interval: 20
agent:
  ppo:
    learning_rate: 0.0005
    gamma: 0.99
    use_gae: true
    gae_tau: 0.97
    entropy_weight: 0.005
    ppo_ratio_clip: 0.2
    gradient_clip: 5
    rollout_length: 5120
    num_mini_batches: 160
    optimization_epochs: 16
    reference_batcher: true
    observation_scale: 1.0
  continuous:
    hidden_sizes: [128, 128]
    activation: tanh
    log_std: head
    log_std_min: -0.6931
    log_std_max: 0.4055
    normalize_observations: true
    normalize_rewards: true
    eval_actions: sample
    reference_adam_drift: true
method_overrides:
  mask-lc: {mask_type: continuous}
  mask-blc: {mask_type: continuous}
  ewc-mh: {ewc_lambda: 10000, ewc_alpha: 0.75}
tasks:
  - {name: "forward", env: cheetah-dir, set: {direction: 1}, label: 0}
  - {name: "backward", env: cheetah-dir, set: {direction: -1}, label: 1}
  - {name: "vel-1.0", env: cheetah-vel, set: {velocity: 1.0}, label: 2}
  - {name: "vel-2.0", env: cheetah-vel, set: {velocity: 2.0}, label: 3}
  - {name: "vel-0.5", env: cheetah-vel, set: {velocity: 0.5}, label: 4}
