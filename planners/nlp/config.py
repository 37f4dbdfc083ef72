"""Settings of the NLP planner (``configs/planner/nlp.yaml``), one frozen dataclass."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from leg_env.config import ConfigError, config_dir, from_dict, load_yaml, parse_yaml
from planners.miqcp.config import PlannerConfig, load_planner_config


@dataclass(frozen=True)
class NlpConfig:
    """Resolutions, terrain smoothing, cost weights and IPOPT options of the NLP.

    Attributes:
        n_t: samples per stance (equal phases, both ends included) where the workspace Ω and
            the true torque limit are imposed: the paper's N_t = 6 of its comparison.
        terrain_smoothing: m, half-width ε of the blend of two neighbouring pieces of ground
            (:mod:`planners.nlp.terrain`): the smooth height is exact beyond ε from every end.
        gap_depth: m below the lowest segment where the smooth ground lies over a gap.
        edge_width: m, width of the edge penalty's fall from 1 at a segment end to 0 inside.
        edge_weight: N s, weight of the edge penalty of each landing foothold in the cost.
        heuristic_flight_time: s, each jump's flight time in the ``heuristic`` initial guess.
        max_jumps: fewest-jumps mode tries 1..max_jumps jumps.
        miqcp_config: the MIQCP config (a bundled name or path) of the comparison and of the
            ``miqcp`` warm start; its ``flight_time``, ``takeoff_vx`` and ``takeoff_vz`` ranges
            bound the NLP's flights too ("the same flight").
        miqcp_overrides: keys of that config changed for the comparison (the paper's
            N_t = 6, N_r = 3, N_θ = 4 in Sec. IV-C).
        ipopt_options: IPOPT options, passed as ``ipopt.<key>``.
    """

    n_t: int
    terrain_smoothing: float
    gap_depth: float
    edge_width: float
    edge_weight: float
    heuristic_flight_time: float
    max_jumps: int
    miqcp_config: str
    miqcp_overrides: dict[str, Any] = field(default_factory=dict)
    ipopt_options: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not 2 <= self.n_t <= 64:
            raise ValueError(f"n_t must be in [2, 64], found {self.n_t}")
        for name in ("terrain_smoothing", "gap_depth", "edge_width", "heuristic_flight_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, found {getattr(self, name)}")
        if self.edge_weight < 0:
            raise ValueError(f"edge_weight must be >= 0 N s, found {self.edge_weight}")
        if not 1 <= self.max_jumps <= 8:
            raise ValueError(f"max_jumps must be in [1, 8], found {self.max_jumps}")

    def miqcp(self) -> PlannerConfig:
        """The MIQCP config of the comparison (``miqcp_config`` with ``miqcp_overrides``)."""
        return load_planner_config(self.miqcp_config, overrides=self.miqcp_overrides)


def load_nlp_config(overrides: dict[str, Any] | None = None) -> NlpConfig:
    """``configs/planner/nlp.yaml`` with ``overrides`` (``{"n_t": 11}``; strings are parsed as
    YAML, as ``--set`` gives them).

    Raises:
        ConfigError: on an unknown key or a bad value, naming it.
    """
    path = config_dir() / "planner" / "nlp.yaml"
    data = dict(load_yaml(path))
    for key, value in (overrides or {}).items():
        if key not in NlpConfig.__dataclass_fields__:
            raise ConfigError(
                f"override {key!r}: unknown key; valid keys are "
                f"{sorted(NlpConfig.__dataclass_fields__)}"
            )
        data[key] = parse_yaml(value) if isinstance(value, str) else value
    return from_dict(NlpConfig, data, str(path))
