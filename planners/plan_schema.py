"""The JSON Schema of the plan JSON, generated from :class:`planners.plan.Plan`,
:class:`planners.plan.PlanJump` and :class:`planners.plan.PlanStats`, so that the schema in
``docs/design.md`` cannot drift from the dataclasses (``python -m planners.plan_schema`` prints
it; ``tests/test_plan_schema.py`` checks the page and validates real plans against it)."""

from __future__ import annotations

import dataclasses
import enum
import json
import types
import typing
from typing import Any

from planners.plan import N_COEFFS, Plan, PlanStats

OPTIONAL_FIELDS = {
    "PlanJump": ("flight_shift",),
    "PlanStats": tuple(f.name for f in dataclasses.fields(PlanStats)),
}
"""Fields written only when set: ``flight_shift`` when nonzero (``PlanJump.to_dict``), a
statistic when not None (``PlanStats.to_dict``: never written as null)."""
IN_STATS = ("message",)
"""Fields of :class:`Plan` that the JSON holds in ``stats`` (``Plan.to_dict``)."""
SIZED = {"grf_x": N_COEFFS, "grf_z": N_COEFFS}
"""Variable-length tuple fields with their fixed length in the JSON."""


def _of(tp: Any, name: str) -> dict[str, Any]:
    """The schema of one annotated type."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        options = [_of(a, name) for a in args if a is not type(None)]
        schema = options[0] if len(options) == 1 else {"anyOf": options}
        return {"anyOf": [schema, {"type": "null"}]} if type(None) in args else schema
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            out = {"type": "array", "items": _of(args[0], name)}
            if name in SIZED:
                out.update(minItems=SIZED[name], maxItems=SIZED[name])
            return out
        return {
            "type": "array",
            "items": _of(args[0], name),
            "minItems": len(args),
            "maxItems": len(args),
        }
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return {"enum": [m.value for m in tp]}
    if dataclasses.is_dataclass(tp):
        return _record(tp, OPTIONAL_FIELDS.get(tp.__name__, ()))
    if origin is dict or tp is dict:
        return {"type": "object"}
    return {int: {"type": "integer"}, float: {"type": "number"}, str: {"type": "string"}}[tp]


def _written(tp: Any) -> Any:
    """``tp`` without None (``X | None`` → ``X``): an optional field's type where written."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        (tp,) = [a for a in typing.get_args(tp) if a is not type(None)]
    return tp


def _record(
    cls: type, optional: tuple[str, ...] = (), inside: tuple[str, ...] = ()
) -> dict[str, Any]:
    """The schema of a dataclass's JSON object; ``inside``: fields written elsewhere."""
    hints = typing.get_type_hints(cls)
    fields = [f.name for f in dataclasses.fields(cls) if f.name not in inside]
    return {
        "type": "object",
        "properties": {
            name: _of(_written(hints[name]) if name in optional else hints[name], name)
            for name in fields
        },
        "required": [name for name in fields if name not in optional],
    }


def plan_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of ``Plan.to_json()``."""
    schema = _record(Plan, inside=IN_STATS)
    stats, hints = schema["properties"]["stats"], typing.get_type_hints(Plan)
    for name in IN_STATS:
        stats["properties"][name] = _of(hints[name], name)
        stats["required"].append(name)
    stats["additionalProperties"] = False  # Plan.from_json refuses an unknown key
    schema["properties"]["final"] = {
        "anyOf": [
            {
                "type": "object",
                "properties": {
                    "segment": {"type": "integer"},
                    "foothold": _of(tuple[float, float], "foothold"),
                },
                "required": ["segment", "foothold"],
            },
            {"type": "null"},
        ]
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "legjump plan",
        **schema,
    }


if __name__ == "__main__":
    print(json.dumps(plan_schema(), indent=2))
