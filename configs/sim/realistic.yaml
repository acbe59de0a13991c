# A real small quadrotor: first-order body-rate and thrust response, linear drag (body axes,
# 1/s), gusty wind (around wind_mean, with the spectrum of an Ornstein-Uhlenbeck process of
# std gust_sigma and correlation time gust_tau, drawn per episode), a thrust coefficient 5 % off the
# controller's model, and sensor latency (control steps of 10 ms). These nominal values hold
# unless randomize=True is passed to the env; then each episode draws from the ranges below.
tau_rate: 0.03
tau_thrust: 0.02
thrust_gain: 0.95
drag: [0.15, 0.15, 0.05]
wind_mean: [0.0, 0.0, 0.0]
gust_sigma: 0.3
gust_tau: 2.0
latency_est: 2
latency_imu: 1
dropout: 0.0
randomize:
  tau_rate: [0.02, 0.04]
  tau_thrust: [0.015, 0.03]
  thrust_gain: [0.9, 1.1]
  drag_xy: [0.05, 0.3]
  drag_z: [0.0, 0.1]
  wind_speed: [0.0, 2.0]
  latency_est: [0, 3]
  latency_imu: [0, 2]
