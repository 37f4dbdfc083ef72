"""Loading an agent runs no code from its files unless ``trust_pickle`` says so (issue 28)."""

import base64
import contextlib
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from agents.agent_dir import ObsStats
from agents.cli import main
from agents.policies import make_policy
from leg_env.config import ConfigError
from leg_env.env import LegJumpEnv

ROOT = Path(__file__).resolve().parent.parent


class Payload:
    """Unpickled, it creates ``marker``: a harmless stand-in for arbitrary code."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


def plant_in_zip(src: Path, dst: Path, marker: Path) -> None:
    """``src`` (an SB3 zip) with the payload as the cloudpickled ``policy_class`` of ``data``."""
    with zipfile.ZipFile(src) as z:
        members = {name: z.read(name) for name in z.namelist()}
    data = json.loads(members["data"])
    data["policy_class"][":serialized:"] = base64.b64encode(pickle.dumps(Payload(marker))).decode()
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(dst, "w") as z:
        for name, body in members.items():
            z.writestr(name, body)


@pytest.fixture
def planted(tmp_path):
    """A copy of ``models/ppo`` whose ``model.zip`` and ``vecnormalize.pkl`` carry the payload."""
    agent = tmp_path / "ppo"
    shutil.copytree(ROOT / "models" / "ppo", agent)
    marker = tmp_path / "ran"
    plant_in_zip(ROOT / "models" / "ppo" / "model.zip", agent / "model.zip", marker)
    (agent / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(marker)))
    return agent, marker


def test_a_planted_agent_directory_loads_safely_and_acts_as_the_committed_one(planted):
    agent, marker = planted
    env = LegJumpEnv()
    obs, _ = env.reset(seed=0)
    action, _ = make_policy(str(agent), env).predict(obs)
    assert not marker.exists()  # neither pickle was read
    committed, _ = make_policy(str(ROOT / "models" / "ppo"), env).predict(obs)
    np.testing.assert_array_equal(action, committed)


def test_pickle_only_files_need_trust_pickle_and_it_is_what_loads_them(planted, capsys):
    agent, marker = planted
    (agent / "vecnormalize.npz").unlink()  # the older layout: statistics only as a pickle
    env = LegJumpEnv()
    with pytest.raises(ConfigError, match=r"vecnormalize\.pkl is a pickle; pass --trust-pickle"):
        make_policy(str(agent), env)
    zip_spec = f"ppo:{agent / 'model.zip'}"
    with pytest.raises(ValueError, match=r"unpickles the checkpoint.*--trust-pickle"):
        make_policy(zip_spec, env)
    assert not marker.exists()
    with pytest.raises(ConfigError, match=r"vecnormalize\.pkl: not a saved VecNormalize"):
        make_policy(str(agent), env, trust_pickle=True)
    assert marker.exists()  # the flag let the pickle run
    assert "warning: --trust-pickle: unpickling" in capsys.readouterr().err
    marker.unlink()
    with contextlib.suppress(Exception):  # the payload is no policy class
        make_policy(zip_spec, env, trust_pickle=True)
    assert marker.exists()


def test_evaluate_refuses_an_sb3_zip_without_trust_pickle(planted, capsys):
    agent, marker = planted
    code = main(["evaluate", "--policy", f"ppo:{agent / 'model.zip'}", "--suite", "easy"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("legjump evaluate: error: policy 'ppo:") and "\n" not in err
    assert "--trust-pickle" in err and not marker.exists()


def test_observation_statistics_round_trip_as_plain_arrays(tmp_path):
    stats = ObsStats(np.arange(3.0), np.ones(3), 7.0, 10.0, 1e-8)
    stats.save(tmp_path / "s.npz")
    back = ObsStats.load(tmp_path / "s.npz")
    np.testing.assert_array_equal(back.normalize_obs(np.ones(3)), stats.normalize_obs(np.ones(3)))
    (tmp_path / "bad.npz").write_bytes(b"junk")
    with pytest.raises(ConfigError, match=r"bad\.npz: not observation statistics"):
        ObsStats.load(tmp_path / "bad.npz")
