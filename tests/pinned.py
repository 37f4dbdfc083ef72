"""The program the search's own tests pin their paper-2 numbers to."""

from planners import load_planner_config


def pinned_config(**overrides):
    """The default planner config without the base clearance group (the paper-2 objectives,
    sequences and repair paths of the search's tests are this program's; they test the
    search, not the groups), with ``overrides``."""
    groups = [g for g in load_planner_config().groups if g != "base_clearance"]
    return load_planner_config(overrides={"groups": groups, **overrides})
