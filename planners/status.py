"""The outcomes of a solve and of a plan, as enums whose members are their strings: the plan
JSON, logs and messages read ``optimal``, never ``PlanStatus.OPTIMAL``."""

from __future__ import annotations

import enum


class _Named(str, enum.Enum):
    """A ``str`` enum that prints and formats as its value (``enum.StrEnum`` from Python 3.11
    on; the project supports 3.10)."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


class SolveStatus(_Named):
    """How one solver call ended (:class:`planners.miqcp.session.Solution`)."""

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    """A solution the solver calls inaccurate, or a round whose proof was stopped."""
    INFEASIBLE = "infeasible"
    """No solution (or none below the cutoff)."""
    TIME_LIMIT = "time_limit"
    ERROR = "error"
    INTERRUPTED = "interrupted"
    """Stopped by the search (``halt``) before it ended: says nothing of the program."""

    @property
    def found(self) -> bool:
        """Whether the solve returned a solution it calls optimal or feasible."""
        return self in (SolveStatus.OPTIMAL, SolveStatus.FEASIBLE)


class PlanStatus(_Named):
    """How a plan was obtained: the plan JSON's ``status`` (docs/design.md)."""

    OPTIMAL = "optimal"
    """Proved optimal (within the MIP gap) for the program the search refined."""
    FEASIBLE = "feasible"
    """Passes ``check_plan``, not proved optimal (a local NLP optimum, a receding chain)."""
    INFEASIBLE = "infeasible"
    """No plan; no jumps."""
    TIME_LIMIT = "time_limit"
    """A solver stopped at its limit before an answer either way."""
    ERROR = "error"
    """A solver failure, or a plan that fails ``check_plan`` (its jumps kept, to draw)."""

    @property
    def feasible(self) -> bool:
        """Whether a plan of this status has jumps that pass ``check_plan``."""
        return self in (PlanStatus.OPTIMAL, PlanStatus.FEASIBLE)

    @classmethod
    def of(cls, solve: SolveStatus) -> PlanStatus:
        """The plan status a search ending with the solver status ``solve`` reports (an
        interrupted solve never ends one)."""
        return cls(solve.value)


class NlpStatus(_Named):
    """How the NLP of a plan ended, its ``stats.nlp_status`` (:mod:`planners.nlp.planner`
    says what each means and the plan status each gives)."""

    LOCAL_OPTIMUM = "local_optimum"
    CHECK_FAILED = "check_failed"
    INFEASIBLE = "infeasible"
    IPOPT_FAILED = "ipopt_failed"
    NO_WARM_START = "no_warm_start"
