algo: ppo
task: hover
timesteps: 20000000
seed: 0
num_envs: 64
env:
  target:
  - circle
  - s-shape
  - random
  - deck
  noise: paper
  randomize:
    r:
    - 0.3
    - 3.0
    v:
    - 0.0
    - 2.0
    omega:
    - 0.0
    - 2.0
action_scale: 1.5
algo_kwargs:
  n_steps: 64
  batch_size: 2048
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
    - 256
    - 256
  log_std_init: -1.7
eval:
  every_steps: 500000
  configs:
  - - 1.0
    - 1.0
    - 0.71
    - circle
  - - 0.3
    - 1.0
    - 1.0
    - circle
  - - 2.0
    - 1.5
    - 1.5
    - random
  - - 2.5
    - 2.0
    - 1.0
    - s-shape
  - - 1.5
    - 1.0
    - 1.0
    - deck
  episodes: 1
  seed: 10000
  max_episode_steps: null
  keep_checkpoints: true
torch_threads: 1
update_threads: null
lr_schedule: linear
max_wall_minutes: 15.0
features: v1i
actions: thrust_vector
privileged: true
critic_mean_error: false
shaping:
  progress: 10.0
  precision: 1.0
  precision_scale: 0.1
curriculum:
  start: 0.2
  until: 0.4
  keys:
  - v
  - omega
  - r
  pace: budget
resume: null
idle_on_touchdown: true
start_noise: {}
oversample: {}
