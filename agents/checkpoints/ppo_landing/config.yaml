algo: ppo
task: landing
timesteps: 14000000
seed: 1
num_envs: 256
env:
  target:
  - circle
  - s-shape
  - random
  - deck
  noise: paper
  reward_weights:
    alive: 0.2
  randomize:
    r:
    - 3.0
    - 5.0
    v:
    - 0.0
    - 2.0
    omega:
    - 0.0
    - 2.0
action_scale: 1.8
algo_kwargs:
  n_steps: 64
  batch_size: 8192
  n_epochs: 10
  learning_rate: 0.0005
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy_kwargs:
  net_arch:
    pi:
    - 128
    - 128
    vf:
    - 128
    - 128
  log_std_init: -1.88
eval:
  every_steps: 500000
  configs:
  - - 4.0
    - 1.0
    - 0.31
    - circle
  - - 4.0
    - 1.0
    - 0.71
    - circle
  - - 3.5
    - 1.0
    - 1.0
    - random
  - - 4.5
    - 1.5
    - 0.8
    - s-shape
  - - 4.0
    - 1.0
    - 0.8
    - deck
  episodes: 1
  seed: 10000
  max_episode_steps: null
  keep_checkpoints: true
torch_threads: 1
update_threads: 2
lr_schedule: linear
max_wall_minutes: 15.0
features: v2n
actions: thrust_vector
privileged: true
critic_mean_error: true
shaping:
  progress: 10.0
  precision: 1.0
  precision_scale: 0.1
  touchdown_bonus: 600.0
curriculum:
  start: 0.1
  until: 0.4
  keys:
  - v
  - omega
  pace: steps
resume: null
idle_on_touchdown: true
start_noise: {}
oversample: {}
