"""The packages of the wheel: the source packages found as usual, plus the repository's
``configs/`` and ``models/`` mapped into it as ``leg_env/_configs`` and ``leg_env/_models``
(package data, read through :func:`leg_env.config.bundled_dir`). The metadata is in
pyproject.toml."""

from setuptools import find_packages, setup

DATA = {"leg_env._configs": "configs", "leg_env._models": "models"}
"""Package name in the wheel → directory of the repository."""

setup(
    packages=find_packages(include=["leg_env*", "planners*", "agents*"]) + list(DATA),
    package_dir=DATA,
    package_data={"leg_env": ["py.typed"], **{name: ["**/*"] for name in DATA}},
)
