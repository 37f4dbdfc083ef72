import dataclasses
import json
import re
from pathlib import Path

import jsonschema
import pytest

from planners.plan_schema import plan_schema

DESIGN = Path(__file__).resolve().parents[1] / "docs" / "design.md"


def test_the_design_page_holds_the_generated_schema():
    block = re.search(
        r"<!-- plan-schema -->\n```json\n(.*?)\n```\n<!-- /plan-schema -->",
        DESIGN.read_text(),
        re.S,
    )
    assert block, "docs/design.md has no plan-schema block"
    assert json.loads(block.group(1)) == plan_schema(), (
        "docs/design.md's plan schema is stale: paste python -m planners.plan_schema"
    )


def test_real_plans_validate_and_a_broken_one_does_not(make_planner, every_stat):
    from leg_env.terrain import load_terrain

    plan = make_planner(load_terrain("paper-1")).plan()
    data = json.loads(plan.to_json())
    jsonschema.validate(data, plan_schema())
    infeasible = make_planner(load_terrain("paper-2")).plan(n_jumps=1)
    jsonschema.validate(json.loads(infeasible.to_json()), plan_schema())
    every = json.loads(dataclasses.replace(plan, stats=every_stat).to_json())
    jsonschema.validate(every, plan_schema())
    for key, value in (("sequnces", 3), ("rounds", None), ("nlp_status", "solved")):
        broken = {**every, "stats": {**every["stats"], key: value}}
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(broken, plan_schema())
    data["jumps"][0]["grf_x"] = data["jumps"][0]["grf_x"][:5]  # five coefficients, not six
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, plan_schema())
