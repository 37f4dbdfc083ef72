import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from leg_env.robot import load_robot
from leg_env.terrain import load_terrain


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def flat():
    return load_terrain("flat")


@pytest.fixture
def rng():
    return np.random.default_rng(1234)


@pytest.fixture(autouse=True, scope="session")
def _cache(tmp_path_factory):
    """SDP torque matrices are cached on disk; tests use a fresh cache of their own."""
    os.environ.setdefault("LEGJUMP_CACHE", str(tmp_path_factory.mktemp("cache")))


@pytest.fixture(scope="session")
def stand_height():
    """The env robot's standing CoM height (m): the planners' at-rest start."""
    from leg_env.env_config import load_env_config

    return load_env_config().stand_height


@pytest.fixture(scope="session")
def make_planner(robot, stand_height):
    """A MIQCP planner on ``terrain`` standing like the env's robot (``robot`` and ``config``
    default to the bundled ones)."""
    from planners import MiqcpPlanner

    def make(terrain, config=None, robot_=None, **kwargs):
        return MiqcpPlanner(robot_ or robot, terrain, config, stand_height=stand_height, **kwargs)

    return make


@pytest.fixture(scope="session")
def every_stat():
    """A ``PlanStats`` with every statistic set (a plan of no one planner), to round-trip."""
    import dataclasses
    import typing

    from planners.plan import PlanStats, WholeCourseCount
    from planners.status import NlpStatus, SolveStatus

    hints = typing.get_type_hints(PlanStats)
    stats = PlanStats(
        **{name: 3 for name, hint in hints.items() if hint == int | None},
        **{name: 0.25 for name, hint in hints.items() if hint == float | None},
        check_violations=("jump 0: torque ratio 1.060 > 1 at t=0.111 s",),
        program="refined",
        whole_course=(
            WholeCourseCount(jumps=1, status=SolveStatus.INFEASIBLE, solve_time_s=0.5),
            WholeCourseCount(jumps=2, status=SolveStatus.OPTIMAL, solve_time_s=1.5),
        ),
        init="miqcp",
        ipopt_status="Solve_Succeeded",
        nlp_status=NlpStatus.CHECK_FAILED,
    )
    assert None not in [getattr(stats, f.name) for f in dataclasses.fields(PlanStats)]
    return stats
