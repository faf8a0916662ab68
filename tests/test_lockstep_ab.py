"""scripts/lockstep_ab.py: the renamed copies of the package, and the lockstep timing of two envs."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

from repo_scripts import ROOT, load_script


@pytest.fixture(scope="module")
def script():
    return load_script("scripts/lockstep_ab.py")


def test_an_exported_copy_imports_as_its_own_package_with_its_assets(script, tmp_path):
    package = script.export(script.WORKTREE, "lipm_ab_copy", tmp_path)
    assert "lipm_push_env." not in (package / "robot" / "model.py").read_text()  # its files("...assets") renamed too
    assert (package / "assets" / "biped.xml").is_file()
    sys.path.insert(0, str(tmp_path))
    try:
        model = importlib.import_module("lipm_ab_copy.robot.model")
        assert model.__file__.startswith(str(tmp_path))
        assert model.asset_path().startswith(str(tmp_path))
        model.build_model()
    finally:
        sys.path.remove(str(tmp_path))
        for name in [n for n in sys.modules if n.startswith("lipm_ab_copy")]:
            del sys.modules[name]


def test_a_revision_is_exported_from_git(script, tmp_path):
    if subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True).returncode != 0:
        pytest.skip("not a git checkout")
    package = script.export("HEAD", "lipm_ab_head", tmp_path)
    assert (package / "control" / "controller.py").is_file() and (package / "assets" / "biped.xml").is_file()


def test_lockstep_times_both_envs_and_tells_whether_they_ran_the_same_steps(script):
    from lipm_push_env.envs.env import LipmPushEnv
    from lipm_push_env.envs.registration import V1_KWARGS

    lines = []
    same = script.lockstep({"a": LipmPushEnv(**V1_KWARGS), "b": LipmPushEnv(**V1_KWARGS)}, 3, 1, 2, lines.append)
    assert len(lines) == 2 and lines[0].startswith("pass 0: a ") and "ratio" in lines[0]
    assert len(same["pass_ratios"]) == 2 and same["minima_ratio"] > 0 and same["same_trajectories"]
    assert set(same["minima_s"]) == {"a", "b"}
    other = script.lockstep({"a": LipmPushEnv(**V1_KWARGS), "b": LipmPushEnv()}, 3, 1, 1, lines.append)
    assert not other["same_trajectories"]  # v0 and v1 observe different things


def test_the_env_id_must_be_registered(script):
    with pytest.raises(ValueError, match="env_id must be one of"):
        script.make_env("lipm_push_env", "LipmPush-v9")
