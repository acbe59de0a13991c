# SAC on HoverPoint, same episodes as configs/rl/ppo_hover.yaml ((r, v, omega) in
# [0.3, 3] x [0, 2] x [0, 2], circle, s-shape, random and deck targets, paper noise, curriculum on
# v, omega and r), actions over the whole box around hover (action_scale 1) and the same
# training-only shaping; at most 15 minutes of wall time. 16 natively batched envs and one
# gradient step per vector step (one per 16 env steps); state-dependent exploration (gSDE,
# log_std_init -3: SAC's default unit-scale noise is +-3 rad/s of random body rate, as for PPO),
# 64x64 networks, batch 256. Not shipped: on this 2-core machine it ran at 1,819 env steps/s
# (1.6M steps in 15 min: the gradient steps are the cost, so one per 16 env steps) and its best in-run validation point was an error of 0.265 m with success
# 0.8 at 1.5M steps, swinging between 0.27 and 0.95 m from one evaluation to the next; the
# shipped PPO's is 0.075 m with success 1.0 (on the validation suite's hover-val split: 0.217 m
# with success 0.81, against the shipped PPO's 0.060 m and 1.0). Earlier runs: 128x128 networks and 2 gradient steps per vector step,
# 570 steps/s, 0.44 m (success 0.2) at 500k steps; 32 envs, one gradient step per vector step and
# SAC's default exploration, 1.96 m at 1.4M steps.
algo: sac
task: hover
timesteps: 20000000
max_wall_minutes: 15.0
seed: 0
num_envs: 16
env:
  target: [circle, s-shape, random, deck]
  noise: paper
  randomize: {r: [0.3, 3.0], v: [0.0, 2.0], omega: [0.0, 2.0]}
features: v1
shaping: {progress: 10.0, precision: 1.0, precision_scale: 0.1}
curriculum: {start: 0.2, until: 0.4, keys: [v, omega, r]}
action_scale: 1.0
algo_kwargs:
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  train_freq: 1
  gradient_steps: 1
  learning_rate: 0.00073
  gamma: 0.99
  tau: 0.02
  ent_coef: auto
  use_sde: true
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -3.0
eval:
  every_steps: 250000
  configs: [[1.0, 1.0, 0.71, circle], [0.3, 1.0, 1.0, circle], [2.0, 1.5, 1.5, random],
            [2.5, 2.0, 1.0, s-shape], [1.5, 1.0, 1.0, deck]]
  episodes: 1
torch_threads: 1
