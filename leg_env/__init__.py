"""legjump's environment layer: robot, terrain, Bézier GRF, jump controller, IO backends, env.

Importing it registers ``LegJump-v3`` (and ``LegJumpHardware-v0``, the same env on the rig:
:mod:`leg_env.hardware`) with Gymnasium::

    import gymnasium as gym
    import leg_env  # noqa: F401

    env = gym.make("LegJump-v3", terrain="paper-2")

The version is Gymnasium's: it goes up when the dynamics or the observation change
(:class:`leg_env.env.LegJumpEnv`'s "Version History"). Only the current one is registered, so
``gym.make`` of an older one raises Gymnasium's ``DeprecatedEnv`` naming it.

Without a display it selects MuJoCo's headless EGL renderer (``MUJOCO_GL=egl``) unless
``MUJOCO_GL`` is set already; MuJoCo reads it when it is first imported.
"""

import os

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import gymnasium as gym

from leg_env.action import ActionBounds, JumpAction, load_action_bounds
from leg_env.robot import RobotParams, load_robot
from leg_env.terrain import Segment, Terrain, generate_terrain, load_terrain

ENV_ID = "LegJump-v3"
"""The id of the env this code runs: agent directories record it (``env_id``)."""
HARDWARE_ENV_ID = "LegJumpHardware-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="leg_env.env:LegJumpEnv")
if HARDWARE_ENV_ID not in gym.registry:
    gym.register(
        id=HARDWARE_ENV_ID,
        entry_point="leg_env.hardware.env:LegJumpHardwareEnv",
        nondeterministic=True,
    )

__all__ = [
    "ENV_ID",
    "HARDWARE_ENV_ID",
    "ActionBounds",
    "JumpAction",
    "RobotParams",
    "Segment",
    "Terrain",
    "generate_terrain",
    "load_action_bounds",
    "load_robot",
    "load_terrain",
]
