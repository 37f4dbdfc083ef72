import pytest

from leg_env.robot import load_robot


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(autouse=True, scope="session")
def _cache(tmp_path_factory):
    import os

    os.environ.setdefault("LEGJUMP_CACHE", str(tmp_path_factory.mktemp("cache")))
