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
