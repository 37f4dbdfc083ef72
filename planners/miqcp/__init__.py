"""The paper's MIQCP jump planner.

Where things are: ``planner`` (the facade, ``MiqcpPlanner``), ``config`` (named configs),
``groups/`` (the constraint groups, one module each), ``builder`` and ``assembly`` (a model from
the config's groups), ``model`` (a built model), ``theta`` (what changes between solves),
``session`` (a worker's solver state), ``search`` (which sequence to solve next, the
incumbent), ``rounds`` (one sequence's rounds), ``parallel`` (where the threads meet),
``refinement``, ``repair``, ``extract`` (solution → Plan), ``diagnose`` (why no plan),
``flight_model`` (plans that agree with a non-ballistic flight); the
paper's maths in ``workspace``, ``torque``, ``stance``, ``flight``, ``footholds``. The method:
``docs/planner.md``.
"""

from planners.miqcp.config import PlannerConfig, load_planner_config
from planners.miqcp.planner import MiqcpPlanner, ProblemTooLarge
from planners.miqcp.solvers import SolverFailed, SolverUnavailable

__all__ = [
    "MiqcpPlanner",
    "PlannerConfig",
    "ProblemTooLarge",
    "SolverFailed",
    "SolverUnavailable",
    "load_planner_config",
]
