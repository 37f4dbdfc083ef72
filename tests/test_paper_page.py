"""docs/paper.md is generated from the committed JSON results and matches them."""

import json
import shutil
from pathlib import Path

from scripts import load_script

ROOT = Path(__file__).resolve().parents[1]


def _generator():
    return load_script("paper_page")


def test_committed_page_is_the_generators_output():
    gen = _generator()
    assert gen.PAGE.read_text() == gen.render(), (
        "docs/paper.md is stale: run python benchmarks/paper_page.py"
    )
    assert gen.main(["--check"]) == 0


def test_page_follows_the_numbers(tmp_path):
    """A changed number in a JSON changes the page, and the verdict follows it."""
    gen = _generator()
    for path in gen.RESULTS.glob("*.json"):
        shutil.copy(path, tmp_path)
    speed = json.loads((tmp_path / "planner_speed.json").read_text())
    row = next(r for r in speed["rows"] if r["case"] == "HiGHS polygon (default)")
    row["solve_s_median"] = 12.345
    (tmp_path / "planner_speed.json").write_text(json.dumps(speed))
    nlp = json.loads((tmp_path / "paper_nlp.json").read_text())
    for r in nlp["rows"]:
        if r["terrain"] == "paper-2" and r["method"] != "MIQCP":
            r["nlp_status"] = "check_failed"
    (tmp_path / "paper_nlp.json").write_text(json.dumps(nlp))
    text = gen.render(tmp_path)
    assert "12.345 s" in text and "no: slower" in text
    assert "yes: no initialization gives a plan that passes check_plan" in text
    assert text != gen.render()
