# PPO on Landing over the paper's fixed-plan ranges: start range r in [3, 5] m, v in [0, 2] m/s,
# omega in [0, 2] rad/s, circle, s-shape, random and deck targets, paper noise; features v2n,
# asymmetric actor-critic, the shaping and curriculum described below; at most 15 minutes of
# wall time. Actions thrust_vector (agents/sb3_features.py): the policy gives the specific force
# in N around hover and a fixed attitude loop, the cascaded controller's inner loop
# (agents/attitude.py), turns it into thrust and body rates, so the policy learns the outer
# loop only. action_scale 1.8 (+-18 m/s^2 per axis): the full thrust the MPCs may use, 20 m/s^2,
# is then reachable along any axis of N (1.5 stops a force along one axis at 15 m/s^2, below
# the 17.4 m/s^2 of horizontal force that 20 m/s^2 leaves beside g, which the fast-turning deck
# starts need); log_std_init -1.88 keeps the exploration noise in m/s^2 of the 1.5 run
# (-1.7 - ln(1.8 / 1.5)). The shipped checkpoint is this config's run (seed 1; 10.6M steps at
# 11.8k steps/s), chosen among its twelve kept checkpoints on landing-val and landing-val-wide
# by scripts/select_checkpoint.py (selection.json beside the model): 10.5M steps, landing-val
# 1.000, landing-val-wide 0.889, e_true 0.113 m over the two: 0.941 of the 34 episodes (its
# other checkpoints from 6.5M steps 0.765-0.912). The same config with seed 0 (10.0M steps at
# 11.1k steps/s): its best of nine kept checkpoints (7.0M) 1.000 and 0.833, 0.912 of the 34,
# e_true 0.158 m; not shipped (below seed 1 on both). Seed 2 (9.2M steps at 10.2k steps/s): its
# best of eight kept checkpoints (7.5M) 0.875 and 0.722, 0.794 of the 34, e_true 0.206 m; from
# 8.0M steps it landed nothing (0.000-0.059 of the 34): the run is not stable to the end.
#
# The thrust-vector run shipped before it (action_scale 1.5, log_std_init -1.7, otherwise this
# config; seed 1, 8.6M steps at 9.6k steps/s: the attitude loop's arithmetic makes the step
# slower), chosen among its seven kept checkpoints: 8.0M steps, landing-val 0.938,
# landing-val-wide 0.778, e_true 0.138 m: 0.853 of the 34 (its other checkpoints 0.735-0.853).
# The body-rate policy shipped before that (actions rates, action_scale 1.0, otherwise that
# config; 11.4M steps): 0.8125 and 0.778, 0.794 of the 34, e_true 0.390 m. On the benchmark the
# 1.5 run landed 0.81 of landing-heldout against the body-rate policy's 0.56: the fast-turning
# deck starts that the body-rate policy lost in the first two seconds land (those that still
# failed landed, but off the plan's track by more than the 0.30 m mean). The 1.5 config with
# timesteps 9M (the learning rate then reaches zero, and the curriculum its full ranges at 3.6M
# steps, within the 15 minutes; 9.0M steps at 10.0k steps/s): its best of twelve kept
# checkpoints (8.5M) 0.75 and 0.722, 0.735 of the 34, e_true 0.267 m; not shipped.
#
# The runs before, all with actions rates (the env's thrust and body rates around hover):
# PPO on Landing over the paper's fixed-plan ranges: start range r in [3, 5] m, v in [0, 2] m/s,
# omega in [0, 2] rad/s, circle, s-shape, random and deck targets, paper noise. Features v2n
# (the plan ahead), asymmetric actor-critic, a precision term and a bonus for a landing that
# stayed landed (without it hovering over the pad pays about as much as landing); curriculum
# on v and omega over the first 40 %; at most 15 minutes of wall time. With contact and the
# settle window: the motors idle once the skids touch down (idle_on_touchdown, as the MPCs and
# the evaluated policy do), so the policy learns the approach and the touchdown.
# Actions over the whole box around hover (action_scale 1) with a smaller log_std_init, as for
# hover and orbit: validation success 0.50 against 0.44 with action_scale 0.5 and log_std_init -1.
# The critic also reads the episode's running mean e_i (critic_mean_error): the bonus is paid
# only if that mean stays below the paper's 0.30 m, which no single state shows, so without it
# the critic could not tell a landing that will pay from one that will not. A 128x128 critic
# (256x256 before) and two torch threads for the updates (update_threads) train 1.8x faster
# here (9.8k against 5.5k steps/s), so the 15 minutes reach 8.9M steps instead of 5.0M.
# 256 envs with minibatches of 8192 (64 and 2048 before: the same 64-step rollouts, a quarter
# of the gradient steps per sample) train at 10.5k steps/s here instead of 7.3k, 9.4M steps in
# 15 min. Features v2n (v2 and the non-inertial frame's velocity v + Omega x p and fictitious
# acceleration 2 Omega x v + Omega x (Omega x p), agents/sb3_features.py): the landings that
# fail start at rest in W beside a target turning at omega >= 1.2 rad/s, a Coriolis-dominated
# manoeuvre in N, and v2 leaves those products to the network. The shipped checkpoint is this
# config's run (seed 1; 11.4M steps at 12.6k steps/s, a faster day), chosen among its twelve kept
# checkpoints (eval.keep_checkpoints) on landing-val and landing-val-wide by
# scripts/select_checkpoint.py (its table: selection.json beside the model): its last, at 11.4M
# steps, landing-val success 0.8125, landing-val-wide 0.778, e_true 0.390 m over the two: 0.794
# of the 34 episodes (its checkpoints at 8.5M and 9.5M: 0.735, at 10.0M and 10.5M: 0.765). The
# checkpoint shipped before (features v2, 8.5M of 9.4M steps at 10.5k steps/s): 0.8125 and 0.667,
# 0.735 of the 34, e_true 0.476 m. With pace: steps its
# curriculum and learning rate follow the steps only, so the checkpoint at 11.4M steps does not
# depend on the machine's speed: max_wall_minutes only decides where the run stops (as
# tests/test_rl.py::test_training_with_pace_steps_is_reproducible checks on a small run).
# Runs before it (coni-gym benchmark --agent runs/RUN/best_model.zip --suite validation
# --split landing-val --json), with pace: budget, eval every 1M steps, 20M timesteps:
#   seed 1 (shipped before; 5.7M steps at 6.4k steps/s, the best at 4.0M): success 0.8125,
#     e_true 0.329 m, touchdown 0.08 m/s, 3.1 deg;
#   the same with seed 0 (8.9M steps at 9.8k steps/s, the best at 8.0M; shipped before):
#     success 0.625, e_true 0.404 m;
#   the same without critic_mean_error, 15 min (9.2M steps):          success 0.5625, e_true 0.824 m;
#   and exploring starts (start_noise {fraction 0.5, vel 1.0, tilt 0.2, rate 0.3}), 15 min on a
#     slower day (5.9M steps at 6.5k steps/s): success 0.625, e_true 0.424 m (its failures: four
#     collisions with the target at omega >= 1, one not landed in time);
#   the config before (256x256 critic, one thread, 5.0M steps):       success 0.50, e_true 0.456 m;
#   features v2i (v2 and the hover policy's error integral), 15 min:  success 0.31, e_true 0.399 m
#     (tracks the plan closer, but lands harder: touchdown tilt 11.6 deg, lateral 0.34 m/s);
#   v2i and touchdown_bonus 1500, 15 min:                            success 0.44, e_true 0.528 m
#     (soft touchdowns, 0.15 m/s, 3.1 deg, every one settled, but only 0.56 of episodes touch down).
#   action_scale 1.15 (a = +1 then reaches the full 20 m/s^2 of thrust the MPCs may use; with 1 the
#     policy's thrust stops at 18.8), 15 min (6.3M steps):             success 0.6875, e_true 0.306 m;
#   features v2w (the errors also on a wider scale), 15 min (6.5M):  success 0.625, e_true 0.419 m;
#   action_scale 1.15 and omega drawn up to 2.4 rad/s, 15 min (7.5M): success 0.5625, e_true 0.351 m.
# On landing-val-wide (18 episodes drawn over the whole training ranges, omega up to 2 rad/s):
#   the shipped checkpoint 0.556 (its failures: 4 ground crashes at omega >= 1.43 in the first
#   1.3-4.5 s, 3 contacts with the vehicle beside the pad at omega 1.1-1.3); action_scale 1.15:
#   0.50; v2w: 0.389; action_scale 1.15 with omega up to 2.4: 0.50;
#   seed 3: 0.278; the two exploring-starts runs: 0.389 and 0.222.
#   This config with action_scale 1.15, 7.0M steps, the best of its nine checkpoints (3.0M):
#   landing-val 0.5625, landing-val-wide 0.444; its last two landed nothing.
#   This config with seed 0, 6.8M steps, the best of its nine (its last, 6.8M): landing-val
#   0.6875, landing-val-wide 0.611 (0.647 of the 34 episodes, against 0.676 for seed 1); seed 2,
#   7.0M steps in 13 min: its best (5.5M) 0.5625 and 0.611 (0.588), its last two 0.06.
#   The 64-env config (shipped before) with seed 1, 6.6M steps: its best kept checkpoint (6.5M)
#   landing-val 0.8125, landing-val-wide 0.556 (0.676 of the 34).
#   128 envs, minibatches of 4096, timesteps 12M (9.1M steps at 10.1k steps/s): its best (7.5M)
#   0.8125 and 0.611 (0.706 of the 34).
#   This config with seed 0 (9.0M steps at 10.0k steps/s): its best (8.5M) 0.8125 and 0.667
#   (0.735 of the 34, as the shipped run; e_true 0.460 against 0.476 m), its last five
#   checkpoints but one at 0.706-0.735. Not swapped in: the same success, and an error 16 mm
#   lower on a mean that the crashes set.
#   512 envs, minibatches of 16384, timesteps 16M (10.7M steps at 11.8k steps/s): it landed
#   nothing before 10M steps; its best, the last, 0.6875 and 0.556 (0.618 of the 34).
#   That 128-env config and oversample {key: omega, low: 1.2, fraction: 0.4} (the hard end of the omega
#   range drawn in 0.64 of the episodes instead of 0.4), timesteps 9M, 8.7M steps: it learned
#   to hover over the pad without touching down (its best kept checkpoint, 4.5M: 0.3125 and
#   0.222; the later ones landed nothing).
#   The v2 config (256 envs) shipped before, seed 1, 9.4M steps: its best (8.5M) 0.8125 and
#   0.667 (0.735 of the 34).
#   This config and oversample drills {key: omega, low: 1.2, fraction: 0.5, seconds: 2.5} (half
#   the episodes, once the curriculum reaches omega 1.2, are 2.5-s drills at omega >= 1.2, cut
#   as time-limit truncations), 10.9M steps at 12.1k steps/s: lower errors (e_true 0.24-0.30 m
#   over the 34 against 0.35-0.39 m) but fewer and unsteady landings, its best (8.5M) 0.8125
#   and 0.611 (0.706 of the 34), the others 0.03-0.68.
#   This config with timesteps 11M (the learning rate then reaches zero by the 15 minutes'
#   end), 10.2M steps at 11.3k steps/s: its best (its last, 10.2M) 0.8125 and 0.722 (0.765 of
#   the 34); its last four checkpoints 0.735-0.765.
#   This config with action_scale 1.15 (thrust up to the full 20 m/s^2, which CoNi-MPC uses in
#   the fast-deck starts that fail), 9.9M steps at 11.0k steps/s (a slower day): it landed
#   nothing on landing-val before 9.5M steps; its best (its last, 9.9M) 0.8125 and 0.556 (0.676
#   of the 34), e_true 0.247 m.
#   This config with n_epochs 5 (half the gradient steps per rollout): 16.9k steps/s, so it
#   reached its 14M timesteps in 13.8 min, but it learned to land later (from 10.5M steps); its
#   best (13.0M) 0.688 and 0.611 (0.647 of the 34).
algo: ppo
task: landing
timesteps: 14000000
max_wall_minutes: 15.0
seed: 1
num_envs: 256
env:
  target: [circle, s-shape, random, deck]
  noise: paper
  reward_weights: {alive: 0.2}
  randomize: {r: [3.0, 5.0], v: [0.0, 2.0], omega: [0.0, 2.0]}
features: v2n
privileged: true
critic_mean_error: true
shaping: {progress: 10.0, precision: 1.0, precision_scale: 0.1, touchdown_bonus: 600.0}
curriculum: {start: 0.1, until: 0.4, keys: [v, omega], pace: steps}
action_scale: 1.8
actions: thrust_vector
algo_kwargs:
  n_steps: 64
  batch_size: 8192
  n_epochs: 10
  learning_rate: 0.0005
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
lr_schedule: linear
policy_kwargs:
  net_arch: {pi: [128, 128], vf: [128, 128]}
  log_std_init: -1.88
eval:
  every_steps: 500000
  keep_checkpoints: true
  configs: [[4.0, 1.0, 0.31, circle], [4.0, 1.0, 0.71, circle], [3.5, 1.0, 1.0, random],
            [4.5, 1.5, 0.8, s-shape], [4.0, 1.0, 0.8, deck]]
  episodes: 1
torch_threads: 1
update_threads: 2
idle_on_touchdown: true
