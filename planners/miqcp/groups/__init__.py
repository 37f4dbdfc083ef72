"""The program's constraint groups, one module each (TOWR's constraint sets).

A config lists the groups its model has (``groups`` in ``configs/planner/*.yaml``); the
builder runs them in the order of :data:`GROUPS`, and each writes its rows, named after it.
The paper's groups are the program of Ding, Li & Park (``paper-only``); legjump's additions
are what the real leg and the env's controller need beyond it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planners.miqcp.groups.base_clearance import base_clearance
from planners.miqcp.groups.cells import cells
from planners.miqcp.groups.clearance import flight_clearance
from planners.miqcp.groups.context import ModelContext
from planners.miqcp.groups.dynamics import dynamics
from planners.miqcp.groups.flight import flight
from planners.miqcp.groups.footholds import footholds
from planners.miqcp.groups.friction import friction
from planners.miqcp.groups.knee_clearance import knee_clearance
from planners.miqcp.groups.landing import landing_speeds
from planners.miqcp.groups.normal_force import normal_force
from planners.miqcp.groups.steps import step_margins
from planners.miqcp.groups.swing import swing_speed
from planners.miqcp.groups.torque import torque


@dataclass(frozen=True)
class Group:
    """A constraint group: its rows, whether it is the paper's, and the groups whose columns
    it reads (they must be in the config too)."""

    rows: Callable[[ModelContext], None]
    paper: bool
    needs: tuple[str, ...] = ()


GROUPS: dict[str, Group] = {
    "flight": Group(flight, paper=True),
    "swing_speed": Group(swing_speed, paper=False, needs=("flight",)),
    "footholds": Group(footholds, paper=True),
    "step_margins": Group(step_margins, paper=False, needs=("footholds",)),
    "landing_speeds": Group(landing_speeds, paper=False),
    "flight_clearance": Group(flight_clearance, paper=False, needs=("flight", "footholds")),
    "base_clearance": Group(base_clearance, paper=False, needs=("flight", "footholds")),
    "knee_clearance": Group(knee_clearance, paper=False, needs=("flight", "footholds")),
    "dynamics": Group(dynamics, paper=True),
    "friction": Group(friction, paper=True, needs=("footholds",)),
    "normal_force": Group(normal_force, paper=False, needs=("friction",)),
    "cells": Group(cells, paper=True, needs=("footholds",)),
    "torque": Group(torque, paper=True, needs=("cells",)),
}
"""Every group, in the order the builder runs them (it makes their columns in this order)."""

PAPER_GROUPS = tuple(name for name, g in GROUPS.items() if g.paper)


def check_groups(names: tuple[str, ...]) -> None:
    """Raise ValueError naming the first unknown group, repeated group or missing need."""
    for name in names:
        if name not in GROUPS:
            raise ValueError(f"groups: unknown group {name!r}; valid are {list(GROUPS)}")
        missing = [n for n in GROUPS[name].needs if n not in names]
        if missing:
            raise ValueError(f"groups: {name!r} needs {missing} in the list too")
    if len(set(names)) != len(names):
        raise ValueError(f"groups: a group is listed twice in {list(names)}")
    for name in ("dynamics", "flight", "footholds"):
        if name not in names:
            raise ValueError(f"groups: {name!r} is needed by every model")


__all__ = ["GROUPS", "PAPER_GROUPS", "Group", "ModelContext", "check_groups"]
