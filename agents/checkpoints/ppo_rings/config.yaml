algo: ppo
task: rings
timesteps: 20000000
seed: 0
num_envs: 64
env:
  target:
  - s-shape
  - circle
  - random
  noise: paper
  reward_weights:
    alive: 0.2
  rim_contact: penalty
  randomize:
    v:
    - 0.0
    - 0.4
    omega:
    - 0.0
    - 0.55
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
  every_steps: 1000000
  configs:
  - - 1.0
    - 0.15
    - 0.3
    - s-shape
  - - 1.0
    - 0.2
    - 0.2
    - circle
  - - 1.0
    - 0.3
    - 0.3
    - random
  - - 1.0
    - 0.0
    - 0.0
    - circle
  episodes: 1
  seed: 10000
  max_episode_steps: null
torch_threads: 1
update_threads: null
lr_schedule: linear
max_wall_minutes: 15.0
features: v2i
privileged: true
critic_mean_error: false
shaping:
  progress: 10.0
  precision: 1.0
  precision_scale: 0.05
curriculum:
  start: 0.2
  until: 0.4
  keys:
  - v
  - omega
resume: null
idle_on_touchdown: true
start_noise: {}
