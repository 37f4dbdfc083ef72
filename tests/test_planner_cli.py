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
    """A refinement that runs out of rounds (max_rounds 1: paper-2's first round adds rows)
    ends with status error: exit 1 and that status, not "infeasible"."""
    rc = main(["plan", "--terrain", "paper-2", "--jumps", "2", "--json", "--set", "max_rounds=1"])
    cap = capfd.readouterr()
    assert rc == 1
    assert json.loads(cap.out)["status"] == "error"
    assert "error: no torque-feasible plan after 1 rounds" in cap.err


def test_plan_takes_a_named_or_a_file_config(tmp_path, capfd):
    """``--config paper-only`` plans with the paper's groups (on paper-2 it lands on the sloped
    stone, as in the paper; the default hops on the flat ground first), a YAML path that
    extends it works too, and ``--set`` applies on top; an unknown config is one line."""
    rc = main(["plan", "--terrain", "paper-2", "--jumps", "2", "--json", "--config", "paper-only"])
    plan = json.loads(capfd.readouterr().out)
    assert rc == 0 and [j["segment"] for j in plan["jumps"]] == [0, 1]
    mine = tmp_path / "mine.yaml"
    mine.write_text("extends: paper-only\nworkers: 1\n")
    args = ["plan", "--terrain", "paper-2", "--jumps", "2", "--json", "--config", str(mine)]
    rc = main([*args, "--set", "n_theta=4"])
    again = json.loads(capfd.readouterr().out)
    assert rc == 0 and again["stats"]["workers"] == 1
    rc = main(["plan", "--terrain", "paper-2", "--config", "fastest"])
    err = capfd.readouterr().err
    assert rc == 1 and "legjump plan: error: unknown planner config 'fastest'" in err
    assert "Traceback" not in err
