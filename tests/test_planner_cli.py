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
