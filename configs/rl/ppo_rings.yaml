# PPO on RingCrossing (four 0.40 m rings at 1 m, figure-8) over slow targets: s-shape, circle
# and random, v in [0, 0.4] m/s, omega in [0, 0.55] rad/s (the benchmark's rings split: v up to
# 0.4, omega up to 0.51), a curriculum on both over the first 40 % of training, paper noise.
# Features v2i (the reference ahead and a leaky integral of the position error), asymmetric
# actor-critic (the critic also sees the rings passed), a sharp precision term, actions over the
# whole box (action_scale 1, log_std_init -1.7, as for the other tasks); at most 15 minutes.
# The change that made it work: env.rim_contact: penalty (a training aid; the in-run evaluation
# and the benchmark use the task's rule). With the task's rule a rim contact ends the episode,
# and a policy that still clipped the first ring never flew the rest of the course: the
# checkpoint shipped before (v and omega up to 0.3, action_scale 0.5, v2, 10 minutes, the rule
# as scored) passed no ring on the validation suite's rings-val split (coni-gym benchmark
# --agent AGENT --suite validation --split rings-val --json; 16 episodes, seeds 10,000+):
#   checkpoint shipped before:                                    success 0.00, e_true 0.156 m;
#   that config with rim_contact penalty and 15 minutes (3.5M steps): success 0.875, 0.014 m;
#   this config (3.7M steps, the best in-run point at 3.7M):      success 1.00, e_true 0.010 m.
algo: ppo
task: rings
timesteps: 20000000
max_wall_minutes: 15.0
seed: 0
num_envs: 64
env:
  target: [s-shape, circle, random]
  noise: paper
  reward_weights: {alive: 0.2}
  rim_contact: penalty
  randomize: {v: [0.0, 0.4], omega: [0.0, 0.55]}
features: v2i
privileged: true
shaping: {progress: 10.0, precision: 1.0, precision_scale: 0.05}
action_scale: 1.0
curriculum: {start: 0.2, until: 0.4, keys: [v, omega]}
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
  configs: [[1.0, 0.15, 0.3, s-shape], [1.0, 0.2, 0.2, circle], [1.0, 0.3, 0.3, random],
            [1.0, 0.0, 0.0, circle]]
  episodes: 1
torch_threads: 1
