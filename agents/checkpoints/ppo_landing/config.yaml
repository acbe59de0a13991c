algo: ppo
task: landing
timesteps: 8000000
seed: 0
num_envs: 64
env:
  target: circle
  target_kwargs:
    v: 1.0
    omega: 0.5
  noise: paper
  randomize:
    r:
    - 3.0
    - 5.0
    v:
    - 0.0
    - 1.5
    omega:
    - 0.05
    - 1.0
action_scale: 0.5
algo_kwargs:
  n_steps: 64
  batch_size: 2048
  n_epochs: 10
  learning_rate: 0.0005
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy_kwargs:
  net_arch:
  - 128
  - 128
  log_std_init: -1.0
eval:
  every_steps: 300000
  configs:
  - - 4.0
    - 1.0
    - 0.31
  - - 4.0
    - 1.0
    - 0.71
  - - 3.3
    - 1.0
    - 1.0
  episodes: 1
  seed: 10000
  max_episode_steps: null
torch_threads: 1
lr_schedule: linear
max_wall_minutes: 5.0
