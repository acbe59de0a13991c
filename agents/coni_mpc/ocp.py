"""The CoNi-MPC optimal-control problem, declared as model, cost, constraints and options.

* Model: :func:`coni_gym.dynamics.relative_dynamics` itself, the target IMU (a_imu) and gyro
  (Omega) entering as parameters held over the horizon (beta = 0, as the paper does), or, with
  ``model="paper19"``, as extra states with zero dynamics and zero weight (the paper's form).
* Discretisation: multiple shooting, RK4 over each interval of ``dt``.
* Cost: least squares on ``p, v, q`` against the reference window and on ``u`` against the input
  reference, the terminal node weighted like the others.
* Constraints: ``T_min <= T <= T_max``, ``|w_i| <= w_max``: the env's action limits
  (:class:`coni_gym.spec.ActionLimits`), never options of their own, so the MPC's bounds and the
  env's clipping are one and the same (:meth:`agents.coni_mpc.ConiMPC.for_env`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from agents.coni_mpc.status import QP_MODES
from coni_gym.config import from_dict, load_yaml
from coni_gym.dynamics import INPUT_DIM, STATE_DIM, relative_dynamics
from coni_gym.spec import check_number

N_PARAMS = 6  # a_imu (3), Omega (3)
MODELS = ("relative10", "paper19")
INPUT_REFERENCES = ("paper", "consistent")
BACKENDS = ("auto", "compiled", "casadi")
#: former options, now the env's action limits (a clear error names where they went)
REMOVED_OPTIONS = ("T_min", "T_max", "w_max")
_WHERE = "coni_mpc"


@dataclass(frozen=True)
class MpcConfig:
    """Every option of the controller; ``configs/agents/coni_mpc.yaml`` holds the same defaults
    (a test checks they agree). Every number is validated on construction (finite, in the range
    given beside it); an error names the option and its accepted range.

    The input bounds are not options: they are the env's action limits
    (``env.unwrapped.limits``, :class:`coni_gym.spec.ActionLimits`)."""

    horizon_steps: int = 20  # [1, 200] intervals N
    dt: float = 0.1  # (0, 10] s per interval
    rk4_steps: int = 1  # [1, 100] RK4 steps per interval
    Q_p: tuple[float, float, float] = (500.0, 500.0, 500.0)  # each [0, 1e9]
    Q_v: tuple[float, float, float] = (10.0, 10.0, 10.0)  # each [0, 1e9]
    Q_q: float = 50.0  # [0, 1e9]
    R_T: float = 1.0  # (0, 1e9]
    R_rates: float = 10.0  # (0, 1e9]
    input_reference: str = "paper"
    model: str = "relative10"
    sqp_iterations: int = 1  # [1, 100]
    qp_iter_max: int = 20  # [1, 10000]
    qp_tol: float = 1e-6  # (0, 1]
    qp_mode: str = "speed_abs"
    qp_warm_start: bool = False
    qp_mu0: float = 1.0  # [0, 1e12] initial barrier parameter of HPIPM; 0 keeps the mode's
    qp_retry_mode: str = "speed"  # a QP the fast mode does not finish is solved again so; "none"
    qp_retry_iter_max: int = 50  # [1, 10000]
    #: solve each QP first without its bounds by one Riccati recursion and call HPIPM only when
    #: that solution violates a bound (the same optimum, several times faster; rti.c)
    qp_riccati_first: bool = True
    time_budget_ms: float | None = None  # None: off (deterministic); else (0, 1e6] ms
    backend: str = "auto"
    #: landing: once the skids touch down (``info["touchdown"]``, the landing gear's contact
    #: switch) the motors idle (T_min, no body rates), as the paper's drone cut its motors
    idle_on_touchdown: bool = True

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        if not isinstance(self.idle_on_touchdown, bool):
            raise ValueError(f"coni_mpc: 'idle_on_touchdown' must be true or false, got "
                             f"{self.idle_on_touchdown!r}")
        num = check_number
        num(_WHERE, "horizon_steps", self.horizon_steps, 1, 200, integer=True)
        num(_WHERE, "dt", self.dt, 0.0, 10.0, lo_open=True)
        num(_WHERE, "rk4_steps", self.rk4_steps, 1, 100, integer=True)
        num(_WHERE, "sqp_iterations", self.sqp_iterations, 1, 100, integer=True)
        num(_WHERE, "qp_iter_max", self.qp_iter_max, 1, 10000, integer=True)
        num(_WHERE, "qp_retry_iter_max", self.qp_retry_iter_max, 1, 10000, integer=True)
        num(_WHERE, "qp_tol", self.qp_tol, 0.0, 1.0, lo_open=True)
        num(_WHERE, "qp_mu0", self.qp_mu0, 0.0, 1e12)
        for name in ("Q_p", "Q_v"):
            vals = getattr(self, name)
            if not isinstance(vals, tuple | list) or len(vals) != 3:
                raise ValueError(f"{_WHERE}: {name!r} must be 3 numbers in [0, 1e9], got {vals!r}")
            for i, v in enumerate(vals):
                num(_WHERE, f"{name}[{i}]", v, 0.0, 1e9)
        num(_WHERE, "Q_q", self.Q_q, 0.0, 1e9)
        num(_WHERE, "R_T", self.R_T, 0.0, 1e9, lo_open=True)
        num(_WHERE, "R_rates", self.R_rates, 0.0, 1e9, lo_open=True)
        if self.time_budget_ms is not None:
            num(_WHERE, "time_budget_ms", self.time_budget_ms, 0.0, 1e6, lo_open=True)
        if not isinstance(self.qp_riccati_first, bool):
            raise ValueError(f"{_WHERE}: 'qp_riccati_first' must be true or false, got "
                             f"{self.qp_riccati_first!r}")
        if not isinstance(self.qp_warm_start, bool):
            raise ValueError(f"{_WHERE}: 'qp_warm_start' must be true or false, got "
                             f"{self.qp_warm_start!r}")
        choices = {"input_reference": INPUT_REFERENCES, "model": MODELS, "backend": BACKENDS,
                   "qp_mode": QP_MODES, "qp_retry_mode": (*QP_MODES, "none")}
        for name, valid in choices.items():
            val = getattr(self, name)
            if val not in valid:
                raise ValueError(f"{_WHERE}: unknown {name} {val!r}; valid: {', '.join(valid)}")

    @property
    def nx(self) -> int:
        return STATE_DIM if self.model == "relative10" else STATE_DIM + 9

    @property
    def state_weights(self) -> np.ndarray:
        w = np.zeros(self.nx)
        w[0:3], w[3:6], w[6:10] = self.Q_p, self.Q_v, self.Q_q
        return w  # target terms of the 19-state form: zero weight

    @property
    def input_weights(self) -> np.ndarray:
        return np.array([self.R_T, self.R_rates, self.R_rates, self.R_rates])


def load_mpc_config(path: str | Path | None = None, **overrides: Any) -> MpcConfig:
    """The YAML defaults, then ``overrides`` (unknown keys are an error naming the valid ones)."""
    data = load_yaml(path or "agents/coni_mpc.yaml")
    data.update(overrides)
    removed = [k for k in REMOVED_OPTIONS if k in data]
    if removed:
        raise ValueError(f"{_WHERE}: {removed} are no MPC options: the input bounds are the env's "
                         "action limits (env.unwrapped.limits, coni_gym.spec.ActionLimits), "
                         "read by ConiMPC.for_env")
    return from_dict(MpcConfig, data, where=str(path or "configs/agents/coni_mpc.yaml"))


# -- model --------------------------------------------------------------------------------------
def continuous_model(cfg: MpcConfig) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """Symbols ``x, u, p`` and ``x_dot`` of the controller's model."""
    u = ca.SX.sym("u", INPUT_DIM)
    p = ca.SX.sym("p", N_PARAMS)
    if cfg.model == "relative10":
        x = ca.SX.sym("x", STATE_DIM)
        return x, u, p, relative_dynamics(x, u, p[0:3], p[3:6])
    # the paper's 19 states: relative state, then the target's Omega, beta and a_imu (p unused)
    x = ca.SX.sym("x", STATE_DIM + 9)
    om, beta, acc = x[10:13], x[13:16], x[16:19]
    xd = relative_dynamics(x[0:10], u, acc, om, beta)
    return x, u, p, ca.vertcat(xd, beta, ca.SX.zeros(6))


def discrete_model(cfg: MpcConfig) -> ca.Function:
    """``F(x, u, p) -> x_next``: RK4 over one interval ``dt`` in ``rk4_steps`` steps."""
    x, u, p, xdot = continuous_model(cfg)
    f = ca.Function("f", [x, u, p], [xdot])
    h = cfg.dt / cfg.rk4_steps
    xn = x
    for _ in range(cfg.rk4_steps):
        k1 = f(xn, u, p)
        k2 = f(xn + h / 2 * k1, u, p)
        k3 = f(xn + h / 2 * k2, u, p)
        k4 = f(xn + h * k3, u, p)
        xn = xn + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("F", [x, u, p], [xn], ["x", "u", "p"], ["x_next"])


def linearization(cfg: MpcConfig) -> ca.Function:
    """All stages at once: ``(X (nx, N), U (nu, N), P (np, N)) -> (X_next, A, B)`` with
    ``A = [A_0 .. A_{N-1}]`` (nx, nx N) and ``B`` (nx, nu N), each block column-major."""
    F = discrete_model(cfg)
    x, u, p = (ca.SX.sym(n, F.size1_in(i)) for i, n in enumerate(("x", "u", "p")))
    xn = F(x, u, p)
    stage = ca.Function("stage", [x, u, p],
                        [xn, ca.densify(ca.jacobian(xn, x)), ca.densify(ca.jacobian(xn, u))])
    return stage.map("coni_lin", "serial", cfg.horizon_steps, [], [])


def u_ref_consistent(x_ref: np.ndarray, u_ref: np.ndarray, imu: np.ndarray, g: float,
                     ) -> np.ndarray:
    """Input reference that holds the reference in the rotating frame: the thrust that gives
    the specific force needed at each reference point, ``a_ref + fictitious + a_imu`` (with the
    reference's own acceleration recovered from the task's at-rest flatness thrust), and the body
    rates ``R_BN Omega`` on top of the task's."""
    from coni_gym.dynamics import quat_to_rot

    acc, om = imu[0:3], imu[3:6]
    p, v = x_ref[:-1, 0:3], x_ref[:-1, 3:6]
    rot = quat_to_rot(x_ref[:-1, 6:10])
    a_ref = u_ref[:, :1] * rot[:, :, 2] - np.array([0.0, 0.0, g])
    force = a_ref + acc + 2.0 * np.cross(om, v) + np.cross(om, np.cross(om, p))
    out = u_ref.copy()
    out[:, 0] = np.einsum("ki,ki->k", force, rot[:, :, 2])
    out[:, 1:4] = u_ref[:, 1:4] + np.einsum("kji,j->ki", rot, om)
    return out
