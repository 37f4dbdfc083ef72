"""``benchmarks/run.py``: it lists every benchmark, fails on an unknown name with one line, and
the README's Benchmarks section names every benchmark there is; and ``agents.stamp``."""

import json
import re
from pathlib import Path

import pytest
from scripts import load_script

ROOT = Path(__file__).resolve().parents[1]


def _runner():
    return load_script("run")


def test_readme_lists_every_benchmark():
    run = _runner()
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Benchmarks", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"benchmarks/(\w+)\.py", section))
    scripts = {p.stem for p in (ROOT / "benchmarks").glob("*.py")} - {"run", "results_readme"}
    assert set(run.benchmarks()) <= scripts
    assert scripts - listed == set(), "benchmarks the README's Benchmarks section does not name"


def test_list_and_unknown_name(capsys):
    run = _runner()
    assert run.main([]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in run.benchmarks())
    assert run.main(["no_such_bench"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown benchmark 'no_such_bench'" in err


def test_write_result_stamps(tmp_path):
    from agents.stamp import stamped, write_result

    path = write_result(tmp_path / "r" / "x.json", {"rows": [stamped({"a": 1})]})
    data = json.loads(path.read_text())
    for st in (data["stamp"], data["rows"][0]["stamp"]):
        assert {"git_commit", "git_dirty", "versions", "cpu", "argv", "date"} <= set(st)
        assert st["versions"]["numpy"]


@pytest.mark.parametrize("name", sorted(_runner().benchmarks()))
def test_every_benchmark_writes_through_write_result(name):
    text = (ROOT / "benchmarks" / f"{name}.py").read_text()
    # a thin call of `legjump benchmark` has its JSON written (stamped) by agents.benchmark
    assert "write_result(" in text or "from agents.benchmark import" in text
    lines = text.splitlines()
    for i, line in enumerate(lines):  # a kept row written directly is stamped just before
        if re.search(r"\.write_text\(\s*json\.dumps", line):
            assert "stamped(" in "\n".join(lines[max(0, i - 3) : i]), f"unstamped: {line}"
