"""Who places the leg at the terrain's start at a reset (the torques are off meanwhile).

On the real rig a person does (:func:`prompt_operator`); on an emulator a PLACE message does
(:func:`emulator_operator`); tests may pass any callable taking a :class:`PlaceRequest`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

from leg_env.terrain import Terrain

if TYPE_CHECKING:
    from leg_env.hardware.rig_io import RigIO


class PlaceRequest(NamedTuple):
    """What the operator is asked at a reset: put the leg at rest at ``qpos`` [x, z, hip, knee]
    (the terrain's start) on ``terrain``; ``rig`` is the backend (``rig.place_emulated``)."""

    qpos: tuple[float, float, float, float]
    terrain: Terrain | None
    rig: RigIO


Operator = Callable[[PlaceRequest], None]


def prompt_operator(request: PlaceRequest) -> None:
    """Ask a person at the rig to place the leg (the torques are off), then press Enter."""
    x, z, qh, qk = request.qpos
    name = request.terrain.name if request.terrain is not None else "the terrain"
    input(
        f"[rig] torques are off. Place the leg at rest on {name}: foot at x = {x:.3f} m, base "
        f"{z:.3f} m high (hip {math.degrees(qh):.0f} deg, knee {math.degrees(qk):.0f} deg), "
        "then press Enter "
    )


def emulator_operator(request: PlaceRequest) -> None:
    """The emulator's operator: a PLACE message puts the leg there."""
    request.rig.place_emulated(request.qpos)


def resolve_operator(operator: str | Operator) -> Operator:
    """``"auto"`` (PLACE on an emulated rig, else a prompt), ``"prompt"``, ``"emulator"`` or
    a callable."""
    if callable(operator):
        return operator
    choices = {"prompt": prompt_operator, "emulator": emulator_operator, "auto": None}
    if operator not in choices:
        raise ValueError(
            f"operator: expected one of {sorted(choices)} or a callable, found {operator!r}"
        )
    if operator == "auto":
        return lambda req: (emulator_operator if req.rig.emulated else prompt_operator)(req)
    return choices[operator]
