# PPO on Orbit (radius drawn in [1, 2] m, height 1.5 m, 8 s a lap, two laps) over moving
# targets: circle, s-shape, random and deck, v in [0, 2] m/s, omega in [0, 1.2] rad/s, paper
# noise. Features v2 (the reference 0.2 / 0.5 s ahead), asymmetric actor-critic, a precision
# term, a curriculum on v and omega; actions around hover over the whole action box
# (action_scale 1) with the hover policy's smaller log_std_init; exploring starts (start_noise:
# half the training episodes start with the drone's velocity, tilt and rates perturbed, so the
# policy meets errors larger than the orbit's own start, up to about 4 m/s at r = 2 m and
# omega = 1.1); at most 15 minutes of wall time (this checkpoint's run shared the machine's two
# cores with another training run: 3.4M steps). The evaluation set adds a large-r, fast-turning
# case, (2, 0.2, 1.0), so the best checkpoint is also chosen on the hardest start.
# (With action_scale 0.5, log_std_init -1 and 8 minutes the best validation error was 0.49 m;
# widening omega to [0, 1.2] without start_noise, with two large-r validation cases, made it
# worse in an earlier session: 0.375 m against 0.249 m on a common validation set, seeds 10000+.)
# On the validation suite's orbit-val split (coni-gym benchmark --agent runs/RUN/best_model.zip
# --suite validation --split orbit-val --json):
#   this config's shipped checkpoint (seed 1, 3.4M steps beside another run): e_true 0.146 m,
#     failures 0.125, no crash (the failures are the two (2, 0.1, 1.1) episodes, whose mean
#     error ends above 0.30 m: 0.45, 0.46 m);
#   the same with seed 0 (3.5M steps): e_true 0.212 m, failures 0.125 (the same two, 0.42,
#     0.45 m), no crash;
#   the same with start_noise vel 2.5 (3.4M steps): e_true 0.147 m, failures 0.125 (the same
#     two, 0.38 m each), no crash;
#   the checkpoint it replaced (omega in [0, 1], no start_noise, 4.8M steps): e_true 0.249 m,
#     failures 0.125, both ground crashes in the first 1.5 s at (2, 0.1, 1.1);
#   start_noise with omega in [0, 1] (3.6M steps): e_true 0.308 m, failures 0.125 (ground
#     crashes at (2, 0.1, 1.1) after 2.8 s);
#   this config with start_noise on 0.3 of the episodes instead of 0.5 (3.2M steps): e_true
#     0.333 m, failures 0.25;
#   features v2i (v2 and the hover policy's error integral), 15 min:  e_true 0.360 m, failures 0.312;
#   r drawn in [1, 2.3] m, 15 min: e_true 0.362 m, failures 0.25;
#   a 128x128 critic, two update threads and critic_mean_error, 15 min (9.6M steps): e_true
#     0.504 m, failures 0.25; 512 envs, 32-step rollouts, 4 epochs, two threads (23.8M steps):
#     e_true 0.311 m, failures 0.125.
algo: ppo
task: orbit
timesteps: 20000000
max_wall_minutes: 15.0
seed: 1
num_envs: 64
env:
  target: [circle, s-shape, random, deck]
  noise: paper
  reward_weights: {alive: 0.2}
  randomize: {r: [1.0, 2.0], v: [0.0, 2.0], omega: [0.0, 1.2]}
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
            [1.5, 2.0, 1.0, s-shape], [2.0, 0.2, 1.0, circle]]
  episodes: 1
torch_threads: 1
start_noise: {fraction: 0.5, vel: 1.5, tilt: 0.3, rate: 0.5}
