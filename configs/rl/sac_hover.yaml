# SAC on HoverPoint, as described below, with actions thrust_vector (agents/sb3_features.py):
# the policy gives the specific force in N around hover (action_scale 1.5: +-15 m/s^2 per axis)
# and the cascaded controller's attitude loop (agents/attitude.py) turns it into thrust and
# body rates. The shipped checkpoint is this config's run (seed 0; 1.8M steps in 15 min at
# 2.0k steps/s), chosen among its five kept checkpoints on hover-val and hover-val-wide by
# scripts/select_checkpoint.py (selection.json beside the model): 1.5M steps, hover-val 1.0,
# hover-val-wide 0.944, e_true 0.088 m: 0.971 of the 34 episodes (its others 0.882-0.971,
# 0.115-0.272 m). The body-rate SAC shipped before (actions rates, action_scale 1.0, otherwise
# this config): 0.882 of the 34, e_true 0.228 m.
#
# The runs before, all with actions rates (the env's thrust and body rates around hover):
# SAC on HoverPoint, same episodes as configs/rl/ppo_hover.yaml ((r, v, omega) in
# [0.3, 3] x [0, 2] x [0, 2], circle, s-shape, random and deck targets, paper noise, curriculum on
# v, omega and r), actions over the whole box around hover (action_scale 1) and the same
# training-only shaping; at most 15 minutes of wall time. As the PPO: feature set v1i (the error
# integral) and an asymmetric actor-critic (privileged: the two Q networks also read the truth,
# agents.sb3_policy.AsymmetricSACPolicy; the actor, which is deployed, the features only).
# 32 natively batched envs and one gradient step per vector step (one per 32 env steps: on
# these 2 cores a gradient step costs about 10 ms, so they set the pace, about 2.1k env steps/s
# and 60k gradient steps in the 15 minutes), batch 512, state-dependent exploration (gSDE,
# log_std_init -3: SAC's default unit-scale noise is +-3 rad/s of random body rate, as for
# PPO), 64x64 networks, fused Adam (torch's one-kernel Adam step: a third of the time of its default step here).
# The shipped checkpoint is this config's run (seed 0, 1.9M steps at 2.1k steps/s), chosen among
# its kept checkpoints (eval.keep_checkpoints) on hover-val and hover-val-wide by
# scripts/select_checkpoint.py (its table: selection.json beside the model): 1.25M steps,
# hover-val success 0.938, hover-val-wide 0.833, e_true 0.228 m over the two: 0.882 of the 34
# episodes (the shipped PPO hover: 0.971, 0.121 m). Other runs, same 15 minutes and
# selection:
#   64 envs (otherwise this config): 3.6M steps at 4.0k steps/s, its best (3.5M) hover-val
#     0.875, hover-val-wide 0.778 (0.824 of the 34), e_true 0.163 m;
#   batch 256 and learning rate 5e-4: 2.3M steps at 2.5k steps/s, its best (2.25M) hover-val
#     0.938, hover-val-wide 0.667 (0.794 of the 34), e_true 0.210 m;
#   the config before (feature set v1, no privileged, 16 envs, batch 256, tau 0.02; kept no
#     checkpoints, so its in-run set only):
#     1.6M steps at 1.8k steps/s, best in-run 0.265 m with success 0.8 at 1.5M steps, swinging
#     between 0.27 and 0.95 m from one evaluation to the next; on hover-val 0.217 m, success 0.81;
#   the same with 128x128 networks and 2 gradient steps per vector step: 570 steps/s, 0.44 m
#     (success 0.2) at 500k steps; with 32 envs and SAC's default exploration: 1.96 m at 1.4M.
algo: sac
task: hover
timesteps: 20000000
max_wall_minutes: 15.0
seed: 0
num_envs: 32
env:
  target: [circle, s-shape, random, deck]
  noise: paper
  randomize: {r: [0.3, 3.0], v: [0.0, 2.0], omega: [0.0, 2.0]}
features: v1i
privileged: true
shaping: {progress: 10.0, precision: 1.0, precision_scale: 0.1}
curriculum: {start: 0.2, until: 0.4, keys: [v, omega, r]}
action_scale: 1.5
actions: thrust_vector
algo_kwargs:
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 512
  train_freq: 1
  gradient_steps: 1
  learning_rate: 0.00073
  gamma: 0.99
  tau: 0.01
  ent_coef: auto
  use_sde: true
policy_kwargs:
  net_arch: [64, 64]
  optimizer_kwargs: {fused: true}
  log_std_init: -3.0
eval:
  every_steps: 250000
  keep_checkpoints: true
  configs: [[1.0, 1.0, 0.71, circle], [0.3, 1.0, 1.0, circle], [2.0, 1.5, 1.5, random],
            [2.5, 2.0, 1.0, s-shape], [1.5, 1.0, 1.0, deck]]
  episodes: 1
torch_threads: 1
