"""The measured figures of README.md and docs/ are the results JSONs': each lives in a results
block that benchmarks/results_readme.py fills, and a committed page whose block differs from
what the JSONs give is stale. Outside the blocks the manual holds no hand-copied figures."""

import json
import re
import shutil

import pytest
from scripts import load_script

STALE = re.compile(
    r"\d+(?:\.\d+)? jumps/s"  # a measured speed
    r"|\b\d+ of (?:the |its )?\d+ `?mixed"  # a measured success count
    r"|(?:in|from) an earlier run|the quietest run|trials ruled out"  # history
)
"""Shapes of a measured figure or of a history note, as they were written by hand."""


@pytest.fixture(scope="module")
def gen():
    return load_script("results_readme")


def _without_blocks(gen, text: str) -> str:
    return gen.BLOCK.sub("", text)


def test_every_results_block_is_the_generators_output(gen):
    stale = [
        str(page.relative_to(gen.ROOT))
        for page in gen.pages()
        if gen.fill(page.read_text(), source=str(page)) != page.read_text()
    ]
    assert not stale, f"{stale} stale: run python benchmarks/results_readme.py"


def test_every_figure_has_a_block_and_the_pages_have_the_key_ones(gen):
    used = {m["name"] for page in gen.pages() for m in gen.BLOCK.finditer(page.read_text())}
    assert used == set(gen.FIGURES)
    readme = (gen.ROOT / "README.md").read_text()
    for name in ("planner-speed", "planner-suites", "agents", "training", "rig-summary"):
        assert f"<!-- results:{name} -->" in readme


def test_no_hand_copied_figure_outside_the_blocks(gen):
    found = {
        str(page.relative_to(gen.ROOT)): STALE.findall(_without_blocks(gen, page.read_text()))
        for page in gen.pages()
        if page.name != "paper.md"  # generated whole by benchmarks/paper_page.py
    }
    assert not {k: v for k, v in found.items() if v}


def test_the_pattern_catches_the_drift_it_is_for():
    for text in (
        "PPO trains at about 100 jumps/s",
        "59 of the 60 `mixed` terrains",
        "in an earlier run: 15, 27",
        "237 jumps/s in the quietest run so far",
        "Three trials ruled out the candidates",
    ):
        assert STALE.search(text), text
    assert not STALE.search("the plans found so far; `link.seq_window` (16)")


def test_a_block_follows_its_json(gen, tmp_path):
    shutil.copy(gen.RESULTS / "train_throughput.json", tmp_path)
    path = tmp_path / "train_throughput.json"
    data = json.loads(path.read_text())
    data["rows"][0]["jumps_per_s"] = 12.5
    path.write_text(json.dumps(data))
    page = "Before.\n\n<!-- results:training -->\nold text\n<!-- /results -->\n\nAfter.\n"
    filled = gen.fill(page, tmp_path)
    assert "| 1 | 12.5 | 1.00 |" in filled and "old text" not in filled
    assert filled.startswith("Before.\n\n<!-- results:training -->\n`train_throughput.json`")
    assert filled.endswith("<!-- /results -->\n\nAfter.\n")
    assert gen.fill(filled, tmp_path) == filled


def test_an_unknown_figure_is_named(gen):
    with pytest.raises(ValueError, match=r"docs/x.md: unknown results block 'speeed'"):
        gen.fill("<!-- results:speeed -->\n<!-- /results -->\n", source="docs/x.md")


def test_an_unclosed_block_is_named(gen):
    page = "<!-- results:training -->\ntext\n"
    with pytest.raises(ValueError, match=r"docs/x.md: a '<!-- results:NAME -->' line without"):
        gen.fill(page, source="docs/x.md")


def test_a_missing_result_is_named(gen, tmp_path):
    with pytest.raises(ValueError, match=r"rig_link.json: no such result"):
        gen.fill("<!-- results:rig-summary -->\n<!-- /results -->\n", tmp_path)


def test_check_fails_on_a_stale_block(gen, tmp_path, monkeypatch, capsys):
    page = tmp_path / "page.md"
    page.write_text("<!-- results:training -->\nhand-copied 100 jumps/s\n<!-- /results -->\n")
    monkeypatch.setattr(gen, "pages", lambda: [page])
    monkeypatch.setattr(gen, "README", tmp_path / "README.md")
    assert gen.main(["--check"]) == 1
    assert f"{page} is stale" in capsys.readouterr().err
    assert gen.main([]) == 0
    assert gen.main(["--check"]) == 0
    assert "jumps per s" in page.read_text()
