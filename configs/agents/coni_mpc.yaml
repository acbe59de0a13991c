# CoNi-MPC (paper section III-C). Weights from the authors' public configuration.
# MpcConfig() in agents/coni_mpc/ocp.py has the same defaults (tests/test_coni_mpc.py checks).
# The input bounds (2 <= T <= 20 m/s^2, |w| <= 3.14 rad/s) are not here: they are the env's
# action limits (env.unwrapped.limits), which ConiMPC.for_env reads.
horizon_steps: 20          # N intervals
dt: 0.1                    # s per interval: a 2 s horizon
rk4_steps: 1               # RK4 steps per interval (multiple shooting)
Q_p: [500.0, 500.0, 500.0]
Q_v: [10.0, 10.0, 10.0]
Q_q: 50.0                  # on each quaternion component, reference in the same hemisphere
R_T: 1.0
R_rates: 10.0
input_reference: paper     # paper: [g, 0, 0, 0]; consistent: thrust and R_BN Omega that hold the reference
model: relative10          # relative10: Omega, a_imu as parameters; paper19: as states (zero weight)
sqp_iterations: 1          # real-time iteration: one Gauss-Newton SQP step per control step
qp_iter_max: 20            # HPIPM speed_abs iterations (a nominal step takes 2-3)
qp_tol: 1.0e-6
qp_mode: speed_abs         # HPIPM mode: speed_abs | speed | balance | robust
qp_warm_start: false
qp_mu0: 1.0                # initial barrier parameter, scaled to this problem's weights
qp_retry_mode: speed       # the rare QP speed_abs does not finish is solved again so (or none)
qp_retry_iter_max: 50
qp_riccati_first: true     # each QP first without bounds (one Riccati recursion, exact when no
                           # bound is active); HPIPM only when that solution violates a bound
time_budget_ms: null       # off: deterministic. A number (ms) or real_time=True: a step slower
                           # than it falls back to the shifted previous solution
backend: auto              # auto: compiled C (HPIPM) from a valid cache or a C compiler, else pure CasADi
idle_on_touchdown: true      # landing: motors idle once the skids touch down (info["touchdown"])
