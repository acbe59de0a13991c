# PPO on HoverPoint: circle target with (r, v, omega) drawn per episode around the paper's
# ranges, paper noise, 64 natively batched envs, at most 5 minutes of wall time on a 2-core
# machine; the best checkpoint on the evaluation set is kept (the policy drifts late in training).
algo: ppo
task: hover
timesteps: 8000000
max_wall_minutes: 5.0
seed: 0
num_envs: 64
env:
  target: circle
  target_kwargs: {v: 1.0, omega: 0.5}
  noise: paper
  randomize: {r: [0.5, 1.5], v: [0.0, 1.8], omega: [0.05, 1.2]}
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
lr_schedule: linear
policy_kwargs:
  net_arch: [128, 128]
  log_std_init: -1.0
eval:
  every_steps: 250000
  configs: [[1.0, 1.0, 0.5], [1.0, 1.5, 1.0]]
  episodes: 2
torch_threads: 1
