"""``LegJumpHardware-v0``: :class:`leg_env.env.LegJumpEnv` on the rig through :class:`RigIO`."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, ClassVar

from leg_env.env import LegJumpEnv, TerrainSpec
from leg_env.env_config import EnvConfig, load_env_config
from leg_env.hardware.config import RigConfig
from leg_env.hardware.placing import Operator
from leg_env.hardware.rig_io import RigIO
from leg_env.robot import RobotParams, load_robot


class LegJumpHardwareEnv(LegJumpEnv):
    """The env of ``LegJump-v3`` (same spaces, reward, termination, ``info``) on the rig.

    Differences, all from the backend: it is not deterministic; ``reset()`` turns the torques
    off and waits for the operator to place the leg at the terrain's start (a prompt, or the
    emulator's PLACE, or ``operator``); the rig's stops end an episode with
    ``terminated=True`` and ``info["failure"]`` ``link_lost`` (no valid reading within the
    watchdog), ``rig_fault``, ``joint_limit`` or ``boom_limit``; ``info`` has the link
    statistics (``link_*``); with ``log_dir`` every tick of every episode goes to a ``.npz``
    there (``legjump log FILE --png out.png`` plots one). ``close()`` turns the torques off and
    ends the session; so do Ctrl-C during a step and the interpreter's exit.

    Args:
        terrain: as for ``LegJump-v3``; an emulator is sent it at reset, on a real rig the
            operator builds it.
        address: the rig, ``"HOST:PORT"`` (default: ``link`` in ``configs/rig/driver.yaml``).
        operator: ``"auto"``, ``"prompt"``, ``"emulator"`` or a callable (see :class:`RigIO`).
        log_dir: directory for the per-tick logs (None: none).
        rig: directory of the rig's files or :class:`RigConfig` (default ``configs/rig/``).
        robot, config, render_mode, record_trajectory, **overrides: as for ``LegJump-v3``.
    """

    metadata: ClassVar[dict[str, Any]] = {**LegJumpEnv.metadata}

    def __init__(
        self,
        terrain: TerrainSpec = None,
        address: str | None = None,
        operator: str | Operator = "auto",
        log_dir: str | os.PathLike | None = None,
        rig: RigConfig | str | None = None,
        robot: RobotParams | str | os.PathLike | None = None,
        config: EnvConfig | str | os.PathLike | None = None,
        render_mode: str | None = None,
        record_trajectory: bool = False,
        **overrides: Any,
    ) -> None:
        robot = robot if isinstance(robot, RobotParams) else load_robot(robot)
        if not isinstance(config, EnvConfig) or overrides:
            config = load_env_config(None if isinstance(config, EnvConfig) else config, **overrides)
        io = RigIO(
            address,
            robot,
            rig,
            config.timestep,
            operator,
            Path(log_dir) if log_dir is not None else None,
        )
        try:
            super().__init__(terrain, robot, config, render_mode, record_trajectory, io=io)
        except BaseException:
            io.close()
            raise

    def step(self, action):
        out = super().step(action)
        _, _, terminated, truncated, info = out
        if terminated or truncated:
            outcome = "success" if info["is_success"] else (info["failure"] or "out_of_jumps")
            self.io.mark_outcome(outcome)
        return out
