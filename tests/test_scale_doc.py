"""docs/scale.md's measured and projected tables are benchmarks/results/scale.json's."""

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_scale_page_holds_the_results_table():
    page = (ROOT / "docs" / "scale.md").read_text()
    block = re.search(r"<!-- scale-table -->\n(.*?)\n<!-- /scale-table -->", page, re.S)
    assert block, "docs/scale.md has no scale-table block"
    table = json.loads((ROOT / "benchmarks" / "results" / "scale.json").read_text())["table"]
    assert block.group(1) == table.strip("\n"), (
        "docs/scale.md is stale: paste benchmarks/results/scale.json's table into its block"
    )
