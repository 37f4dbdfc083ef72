"""The program the search's own tests pin their paper-2 numbers to."""

from planners import load_planner_config


def pinned_config(**overrides):
    """The default planner config without the base and knee clearance groups (the paper-2
    objectives, sequences and repair paths of the search's tests are this program's; they test
    the search, not the groups), with ``overrides``."""
    later = ("base_clearance", "knee_clearance")  # groups added after the numbers were pinned
    groups = [g for g in load_planner_config().groups if g not in later]
    return load_planner_config(overrides={"groups": groups, **overrides})
