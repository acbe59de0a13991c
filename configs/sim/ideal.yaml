# The paper's numerical simulation: commanded body rates and thrust act at once,
# no drag, no wind, no latency.
tau_rate: 0.0
tau_thrust: 0.0
thrust_gain: 1.0
drag: [0.0, 0.0, 0.0]
wind_mean: [0.0, 0.0, 0.0]
gust_sigma: 0.0
gust_tau: 2.0
latency_est: 0
latency_imu: 0
dropout: 0.0
randomize: {}
