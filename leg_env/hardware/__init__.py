"""The rig behind the env API: wire protocol, the ``RigIO`` backend, ``LegJumpHardware-v0``,
and an emulated boom rig (``legjump rig emulate``). ``docs/hardware.md`` is the manual.

    import gymnasium as gym
    import leg_env  # registers LegJump-v0 and LegJumpHardware-v0

    env = gym.make("LegJumpHardware-v0", terrain="paper-2", address="127.0.0.1:9870")
"""

from leg_env.hardware.config import RigConfig, load_rig_config
from leg_env.hardware.link import RigRefused, RigUnreachable
from leg_env.hardware.placing import PlaceRequest
from leg_env.hardware.rig_io import RigIO


def __getattr__(name: str):
    # the emulator is imported on use, so that ``python -m leg_env.hardware.emulator`` runs it
    # as __main__ without a second copy in sys.modules
    if name in ("FaultSpec", "RigEmulator"):
        from leg_env.hardware import emulator

        return getattr(emulator, name)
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
