"""benchmarks/results/README.md is generated from the committed JSON results and matches them."""

import json
import shutil
from pathlib import Path

import pytest
from scripts import load_script

ROOT = Path(__file__).resolve().parents[1]


def _generator():
    return load_script("results_readme")


def test_committed_readme_is_the_generators_output():
    gen = _generator()
    text = gen.render()
    assert (ROOT / "benchmarks" / "results" / "README.md").read_text() == text, (
        "benchmarks/results/README.md is stale: run python benchmarks/results_readme.py"
    )
    assert gen.main(["--check"]) == 0
    for stem, (title, _) in gen.SECTIONS.items():
        assert f"## {title}" in text and f"`{stem}.json`" in text


def test_readme_follows_the_numbers(tmp_path):
    gen = _generator()
    shutil.copy(gen.RESULTS / "train_throughput.json", tmp_path)
    data = json.loads((tmp_path / "train_throughput.json").read_text())
    data["rows"][0]["jumps_per_s"] = 123.4
    (tmp_path / "train_throughput.json").write_text(json.dumps(data))
    text = gen.render(tmp_path)
    assert "| 1 | 123.4 | 1.00 |" in text
    assert "Planner speed" not in text  # only the JSONs present


def test_a_result_without_a_section_is_named(tmp_path):
    gen = _generator()
    (tmp_path / "new_bench.json").write_text("{}")
    with pytest.raises(ValueError, match=r"new_bench.json: no section for benchmark 'new_bench'"):
        gen.render(tmp_path)
