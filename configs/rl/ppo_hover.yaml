# PPO on HoverPoint: circle target with (r, v, omega) drawn per episode around the paper's
# ranges, paper noise, 32 natively batched envs.
algo: ppo
task: hover
timesteps: 3000000
seed: 0
num_envs: 32
env:
  target: circle
  target_kwargs: {v: 1.0, omega: 0.5}
  noise: paper
  randomize: {r: [0.5, 1.5], v: [0.0, 1.8], omega: [0.05, 1.2]}
action_scale: 0.5
algo_kwargs:
  n_steps: 128
  batch_size: 1024
  n_epochs: 5
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -1.0
eval:
  every_steps: 250000
  configs: [[1.0, 1.0, 0.5], [1.0, 1.5, 1.0]]
  episodes: 1
torch_threads: 1
