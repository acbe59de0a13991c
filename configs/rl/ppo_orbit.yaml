# PPO on Orbit (radius drawn in [1, 2] m, height 1.5 m, 8 s a lap, two laps) over moving
# targets: circle, s-shape, random and deck, v in [0, 2] m/s, omega in [0, 1] rad/s, paper
# noise. Features v2 (the reference 0.2 / 0.5 s ahead), asymmetric actor-critic, a precision
# term, a curriculum on v and omega; actions around hover over the whole action box
# (action_scale 1) with the hover policy's smaller log_std_init; at most 15 minutes of wall
# time. (With action_scale 0.5, log_std_init -1 and 8 minutes the best validation error was
# 0.49 m; widening omega to [0, 1.2] with two large-r validation cases made it worse here:
# 0.375 m against 0.249 m on a common validation set, seeds 10000+.)
# On the validation suite's orbit-val split (coni-gym benchmark --agent runs/RUN/best_model.zip
# --suite validation --split orbit-val --json):
#   this config's shipped checkpoint:                                 e_true 0.249 m, failures 0.125;
#   features v2i (v2 and the hover policy's error integral), 15 min:  e_true 0.360 m, failures 0.312;
#   r drawn in [1, 2.3] m (the benchmark's failures: r = 1.85, 1.97), 15 min: e_true 0.362 m,
#     failures 0.25.
#   a 128x128 critic, two update threads and critic_mean_error, 15 min (9.6M steps): e_true
#     0.504 m, failures 0.25; 512 envs, 32-step rollouts, 4 epochs, two threads (23.8M steps):
#     e_true 0.311 m, failures 0.125.
algo: ppo
task: orbit
timesteps: 20000000
max_wall_minutes: 15.0
seed: 0
num_envs: 64
env:
  target: [circle, s-shape, random, deck]
  noise: paper
  reward_weights: {alive: 0.2}
  randomize: {r: [1.0, 2.0], v: [0.0, 2.0], omega: [0.0, 1.0]}
features: v2
privileged: true
shaping: {progress: 10.0, precision: 1.0, precision_scale: 0.1}
curriculum: {start: 0.0, until: 0.4, keys: [v, omega]}
action_scale: 1.0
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
  every_steps: 1000000
  configs: [[1.5, 1.0, 0.5, circle], [1.5, 1.5, 0.8, random], [1.5, 1.0, 0.5, deck],
            [1.5, 2.0, 1.0, s-shape]]
  episodes: 1
torch_threads: 1
