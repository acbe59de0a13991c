# PPO on HoverPoint over the paper's fixed-point ranges, as described below, with actions
# thrust_vector (agents/sb3_features.py): the policy gives the specific force in N around hover
# (action_scale 1.5: +-15 m/s^2 per axis) and a fixed attitude loop, the cascaded controller's
# inner loop (agents/attitude.py), turns it into thrust and body rates, so the policy learns
# the outer loop only. The shipped checkpoint is this config's run (seed 0; 3.0M steps in 15
# min at 3.3k steps/s on a slow day), chosen among its four kept checkpoints (1.5M-3.0M steps,
# eval.keep_checkpoints) on hover-val and hover-val-wide by scripts/select_checkpoint.py
# (selection.json beside the model): its last, 3.0M steps, success 1.0 on both, e_true 0.024 m
# over the 34 episodes (the others 0.026-0.034 m, all with success 1.0). The body-rate policy
# shipped before (actions rates, action_scale 1.0, otherwise this config; 3.0M of 5.0M steps):
# 0.971 of the 34, e_true 0.121 m.
#
# The runs before, all with actions rates (the env's thrust and body rates around hover):
# PPO on HoverPoint over the paper's fixed-point ranges: (r, v, omega) drawn per episode in
# [0.3, 3] x [0, 2] x [0, 2] (r from 0.3 to cover Table II's r = 0.3), circle, s-shape, random
# and deck targets (a quarter of the 64 envs each), paper noise. Asymmetric actor-critic (the
# critic also reads the true state), actions around hover over the whole action box
# (action_scale 1: thrust up to 18.8 m/s^2, which omega^2 r = 12 m/s^2 needs; a smaller
# log_std_init keeps the exploration of scale 0.5), training-only precision and potential-based
# progress terms, a curriculum on v, omega and r over the first 40 % of training; at most 15
# minutes of wall time on this 2-core machine. Features v1i: v1 and a leaky integral of the
# position error (agents/sb3_features.py), because the memoryless v1 policy held steady offsets
# larger than its step-to-step jitter. The best checkpoint on the validation set (seeds 10000+, never a
# benchmark seed) is shipped. On the validation suite's hover-val split (coni-gym benchmark
# --agent runs/RUN/best_model.zip --suite validation --split hover-val --json):
#   this config (v1i, integrand clipped to 0.2 m), 3.0M of 5.0M steps: 0.060 m, success 1.0;
#   v1i with the integrand clipped to 2 m, 15 min:                   0.207 m, success 0.875
#     (0.018-0.07 m on 12 episodes, 2 fast random targets lost);
#   features v1, 12 min (the checkpoint shipped before), 3.0M steps:  0.086 m, success 1.0;
#   features v1, 15 min, an evaluation every 500k steps:              0.230 m, success 0.81.
#   this config with a 128x128 critic and two update threads (7.6M steps): 0.066 m, success 1.0;
#     and with critic_mean_error too (10.2M steps; its best in-run point 0.30 m, success 0.8):
#     not better, not evaluated further.
#   this config and exploring starts (start_noise {fraction 0.5, vel 1.5, tilt 0.3, rate 0.5}),
#     15 min beside another run on a slow day (3.0M steps): its best in-run point 0.33 m,
#     success 0.8; not evaluated further.
#   action_scale 1.15 (a = +1 reaches the full 20 m/s^2 of thrust; with 1 it stops at 18.8), 15 min
#     on a slow day (3.7M steps): hover-val 0.221 m, success 0.875;
#   and a 128x128 critic, two update threads and precision_scale 0.03 (6.6M steps): 0.301 m,
#     success 0.875 (two fast random targets lost).
#   r drawn in [0, 2] (hover-heldout's range) instead of [0.3, 3], a 128x128 critic, two update
#     threads, curriculum pace: steps, 6.5M steps in 14 min, its best of eight kept checkpoints
#     on hover-val and hover-val-wide (scripts/select_checkpoint.py; 3.0M steps): hover-val
#     0.075 m, success 0.938; hover-val-wide 0.198 m, 0.944 (this config's: 0.060 m, 1.0;
#     0.176 m, 0.944).
#   128 envs, minibatches of 4096, two update threads, curriculum pace: steps, timesteps 9M and
#     oversample {key: omega, low: 1.2, fraction: 0.4} (0.64 of the episodes at omega >= 1.2
#     rad/s), 6.8M steps in 15 min: all seven kept checkpoints hover-val 0.938, hover-val-wide
#     0.944 (the best, 4.5M: 0.941 of the 34 against this config's 0.971; 0.143 m against 0.121).
#   256 envs, minibatches of 8192, two update threads, curriculum pace: steps, timesteps 6.5M,
#     6.1M steps in 15 min: its best of eight kept checkpoints, the last, hover-val 1.0,
#     hover-val-wide 0.833 (0.912 of the 34, e_true 0.119 m), still improving at the end.
#   features v1in (v1i and the non-inertial frame's velocity and fictitious acceleration,
#     agents/sb3_features.py), otherwise this config, 4.2M steps on a slow day: its best (2.0M)
#     0.938 and 0.889 (0.912 of the 34, 0.194 m).
#   this config and drills (oversample {key: omega, low: 1.2, fraction: 0.5, seconds: 2.5}),
#     4.1M steps: its in-run set at 0.39-0.52 m (this config's: 0.075 m); not evaluated further.
algo: ppo
task: hover
timesteps: 20000000
max_wall_minutes: 15.0
seed: 0
num_envs: 64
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
  n_steps: 64
  batch_size: 2048
  n_epochs: 10
  learning_rate: 0.0005
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
lr_schedule: linear
policy_kwargs:
  net_arch: {pi: [128, 128], vf: [256, 256]}
  log_std_init: -1.7
eval:
  every_steps: 500000
  keep_checkpoints: true
  configs: [[1.0, 1.0, 0.71, circle], [0.3, 1.0, 1.0, circle], [2.0, 1.5, 1.5, random],
            [2.5, 2.0, 1.0, s-shape], [1.5, 1.0, 1.0, deck]]
  episodes: 1
torch_threads: 1
