"""CoNi-MPC: the paper's controller (problem in ``ocp``, solvers in ``solver``, agent in ``agent``)."""

from agents.coni_mpc.agent import ConiMPC
from agents.coni_mpc.ocp import MpcConfig, load_mpc_config

__all__ = ["ConiMPC", "MpcConfig", "load_mpc_config"]
