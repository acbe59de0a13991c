"""Solver statuses and statistics: one definition for Python and for the C glue (``rti.c``).

:class:`SolveStatus` and the order of :class:`SolverStats`' fields are the single source; the
build writes them into a generated header, ``rti_status.h`` (:func:`c_header`), that ``rti.c``
includes, so C and Python cannot disagree. The header also checks at compile time that the
HPIPM codes it mirrors (statuses 0-4, the QP modes) are HPIPM's own.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import IntEnum

import numpy as np

#: HPIPM's modes, in the order of its ``enum hpipm_mode``
QP_MODES = ("speed_abs", "speed", "balance", "robust")
#: what ``rti_step_batch`` does with a row (:class:`agents.coni_mpc.solver.BatchedRTI`): nothing
#: (its guess's first input out), the first solve of an episode, a later step
BATCH_MODES = ("skip", "first", "next")


class SolveStatus(IntEnum):
    """Outcome of one control step (``agent.stats["status"]`` is :attr:`label`).

    0-4 are HPIPM's ``enum hpipm_status``; 10 comes from the C glue; 20 and above are decided
    by the agent in Python before or after the solver runs."""

    OK = 0
    QP_MAX_ITER = 1  # HPIPM: iteration limit reached (after the retry, when there is one)
    QP_MIN_STEP = 2  # HPIPM: minimum step length reached
    QP_NAN = 3  # HPIPM: NaN in the solution, or a non-finite step in the glue
    QP_INCONSISTENT = 4  # HPIPM: inconsistent equality constraints
    MODEL_EVAL = 10  # the generated linearisation returned an error
    NON_FINITE_INPUT = 20  # NaN or inf in the measurements of the observation
    TIME_BUDGET = 21  # real-time mode only: the solve took longer than time_budget_ms
    EXCEPTION = 22  # the solver or the reference raised
    MALFORMED_INPUT = 23  # observation or info of the wrong type or shape (e.g. info["t"] = None)

    @property
    def label(self) -> str:
        return self.name.lower()


#: statuses that the C glue itself returns (the others are Python's)
C_STATUSES = tuple(s for s in SolveStatus if s < 20)
#: HPIPM's own names for the statuses it defines
_HPIPM_STATUS = {SolveStatus.OK: "SUCCESS", SolveStatus.QP_MAX_ITER: "MAX_ITER",
                 SolveStatus.QP_MIN_STEP: "MIN_STEP", SolveStatus.QP_NAN: "NAN_SOL",
                 SolveStatus.QP_INCONSISTENT: "INCONS_EQ"}


@dataclass(slots=True)
class SolverStats:
    """Statistics of the last solver step (``solver.stats``).

    Keys (the order is the C array's, see :func:`c_header`):

    * ``status``: :class:`SolveStatus` of the step (an ``int`` if the solver returned a code
      this module does not know);
    * ``qp_iterations``: interior-point iterations of the step, a retry's included;
    * ``solve_time_s``: wall time of the step in the solver (linearisation + QP), seconds;
    * ``res_stat``, ``res_eq``, ``res_ineq``, ``res_comp``: HPIPM's maximum residuals
      (stationarity, equalities, inequalities, complementarity) of the QP solve that produced
      the solution (the retry's, after a retry); 0 when that solve ran in ``speed_abs``
      mode (HPIPM computes none there: the default's nominal steps) and in the pure-CasADi
      solver;
    * ``active_u0``: an input bound is active at the first node;
    * ``active_any``: an input bound is active anywhere on the horizon;
    * ``max_step``: the largest ``|du|`` of the step's last SQP iteration;
    * ``qp_retries``: QPs solved again in the retry mode since the solver was created;
    * ``riccati``: SQP iterations of the step whose QP had no bound active, so that one
      Riccati recursion solved it exactly (``qp_riccati_first``; HPIPM was not called, its
      residuals are 0 and ``qp_iterations`` counts only the others).
    """

    status: SolveStatus | int = SolveStatus.OK
    qp_iterations: int = 0
    solve_time_s: float = 0.0
    res_stat: float = 0.0
    res_eq: float = 0.0
    res_ineq: float = 0.0
    res_comp: float = 0.0
    active_u0: bool = False
    active_any: bool = False
    max_step: float = 0.0
    qp_retries: int = 0
    riccati: int = 0

    @classmethod
    def from_array(cls, a: np.ndarray) -> SolverStats:
        code = int(a[0])
        try:
            status: SolveStatus | int = SolveStatus(code)
        except ValueError:
            status = code
        return cls(status, int(a[1]), float(a[2]), float(a[3]), float(a[4]), float(a[5]),
                   float(a[6]), bool(a[7]), bool(a[8]), float(a[9]), int(a[10]), int(a[11]))

    def as_dict(self) -> dict[str, float | int | bool]:
        return {f: getattr(self, f) for f in STAT_FIELDS}


#: the statistics array's layout, shared with C (``RTI_STAT_<NAME>`` indices)
STAT_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(SolverStats))
N_STATS = len(STAT_FIELDS)
STAT_INDEX: dict[str, int] = {name: i for i, name in enumerate(STAT_FIELDS)}


def c_header() -> str:
    """``rti_status.h``: statuses, QP modes and statistics indices for ``rti.c``."""
    lines = ["/* Generated from agents/coni_mpc/status.py by the solver build: do not edit. */",
             "#ifndef RTI_STATUS_H", "#define RTI_STATUS_H", "#include \"hpipm_common.h\"", ""]
    lines += [f"#define RTI_{s.name} {int(s)}" for s in C_STATUSES]
    lines += [f"#define RTI_MODE_{m.upper()} {i}" for i, m in enumerate(QP_MODES)]
    lines += [f"#define RTI_BATCH_{m.upper()} {i}" for i, m in enumerate(BATCH_MODES)]
    lines += [f"#define RTI_STAT_{name.upper()} {i}" for i, name in enumerate(STAT_FIELDS)]
    lines += [f"#define RTI_N_STATS {N_STATS}"]
    lines += [""]
    lines += [f"_Static_assert(RTI_{s.name} == {h}, \"status {s.name} is not HPIPM's {h}\");"
              for s, h in _HPIPM_STATUS.items()]
    lines += [f"_Static_assert(RTI_MODE_{m.upper()} == {m.upper()}, \"HPIPM mode {m}\");"
              for m in QP_MODES]
    lines += ["", "#endif", ""]
    return "\n".join(lines)
