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
