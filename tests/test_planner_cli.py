import json

from agents.cli import main


def test_plan_json_and_png(tmp_path, capfd):
    png = tmp_path / "plan.png"
    rc = main(["plan", "--terrain", "flat", "--jumps", "1", "--json", "--png", str(png)])
    cap = capfd.readouterr()
    assert rc == 0
    assert json.loads(cap.out)["status"] == "optimal"  # stdout: the JSON only
    assert png.stat().st_size > 1000
    # progress on stderr: each solver round, then the incumbent
    assert "1 jump(s), segments [], round 1: optimal" in cap.err
    assert "1 jump(s): incumbent" in cap.err


def test_infeasible_exit_code(tmp_path, capfd):
    terrain = tmp_path / "far.yaml"
    terrain.write_text(
        "name: far\nsegments:\n  - [[-0.5, 0.0], [2.5, 0.0]]\ngoal: [2.3, 2.45]\nstart: 0.0\n"
    )
    rc = main(["plan", "--terrain", str(terrain), "--jumps", "1", "--json"])
    cap = capfd.readouterr()
    assert rc == 2
    assert json.loads(cap.out)["status"] == "infeasible"
    assert "infeasible" in cap.err


def test_search_without_a_proof_is_not_called_infeasible(capfd):
    """A refinement that runs out of rounds (max_rounds 1: paper-1's first round adds rows)
    ends with status error: exit 1 and that status, not "infeasible"."""
    rc = main(["plan", "--terrain", "paper-1", "--jumps", "2", "--json", "--set", "max_rounds=1"])
    cap = capfd.readouterr()
    assert rc == 1
    assert json.loads(cap.out)["status"] == "error"
    assert "error: no torque-feasible plan after 1 rounds" in cap.err
