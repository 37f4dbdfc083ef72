from agents.cli import main


def test_demo_writes_summary_plot_and_video(tmp_path, capsys):
    code = main(
        ["demo", "--terrain", "paper-1", "--out", str(tmp_path), "--width", "160", "--height", "96"]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    assert "outcome: SUCCESS" in out
    assert (tmp_path / "summary.txt").read_text().count("jump") >= 2
    assert (tmp_path / "demo.png").stat().st_size > 10_000
    video = tmp_path / "demo.mp4"
    assert video.exists() and video.stat().st_size > 1_000


def test_terrain_command(tmp_path, capsys):
    assert main(["terrain", "paper-2", "--png", str(tmp_path / "p.png")]) == 0
    assert "paper-2: 3 segments" in capsys.readouterr().out
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"


def test_rollout_command_with_actions_file(tmp_path, capsys):
    acts = tmp_path / "a.json"
    acts.write_text(
        '[{"grf_x": [12, 12, 12, 12], "grf_z": [24, 24, 24, 24], "foot_target": [0.12, -0.27]}]'
    )
    code = main(
        ["rollout", "--terrain", "flat", "--actions", str(acts), "--png", str(tmp_path / "r.png")]
    )
    assert code == 0
    assert "flat: success after 1 jump(s)" in capsys.readouterr().out
    bad = tmp_path / "b.json"
    bad.write_text("[[1, 2, 3]]")
    assert main(["rollout", "--terrain", "flat", "--actions", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "legjump rollout: error: " in err
    assert "action 0: action: expected shape (10,), found (3,)" in err
