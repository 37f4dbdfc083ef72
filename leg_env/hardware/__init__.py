"""The rig behind the env API: wire protocol, the ``RigIO`` backend, ``LegJumpHardware-v0``,
and an emulated boom rig (``legjump rig emulate``). ``docs/hardware.md`` is the manual.

    import gymnasium as gym
    import leg_env  # registers LegJump-v3 and LegJumpHardware-v0

    env = gym.make("LegJumpHardware-v0", terrain="paper-2", address="127.0.0.1:9870")
"""

from leg_env.hardware.config import RigConfig, load_rig_config
from leg_env.hardware.link import RigRefused, RigUnreachable
from leg_env.hardware.placing import PlaceRequest
from leg_env.hardware.rig_io import RigIO


def __getattr__(name: str):
    # the emulator is imported on use: it builds MuJoCo models, which a controller never needs
    if name == "FaultSpec":
        from leg_env.hardware.faults import FaultSpec

        return FaultSpec
    if name == "RigEmulator":
        from leg_env.hardware.emulator import RigEmulator

        return RigEmulator
    raise AttributeError(f"module 'leg_env.hardware' has no attribute {name!r}")


__all__ = [
    "FaultSpec",
    "PlaceRequest",
    "RigConfig",
    "RigEmulator",
    "RigIO",
    "RigRefused",
    "RigUnreachable",
    "load_rig_config",
]
