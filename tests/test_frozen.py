"""LipmPush-v0 to -v3 are frozen: their shipped policies and baselines were made on them, so their
trajectories must not move.

Where a hash is recorded for the installed MuJoCo release and this CPU kind, each version's
episodes (12 for v0, 120 for v1 to v3) must hash to it; where none is, the 900 episodes of v0's
evaluation must end as recorded (v0's check never skips), and v1-v3's skip, naming the
release and CPU kind no hash is recorded for."""

from __future__ import annotations

import sys

import mujoco
import pytest
from repo_scripts import load_script


@pytest.fixture(scope="module")
def script():
    return load_script("scripts/env_fingerprint.py")


def test_v0_is_as_frozen(script):
    expected = script.recorded_hash()
    if expected is not None:
        digest = script.fingerprint(12)
        assert digest == expected, (
            f"LipmPush-v0's hash {digest} is not the one recorded for MuJoCo {mujoco.__version__} on {script.cpu_kind()}: {expected}"
        )
    else:
        assert script.check_outcomes() == 0


def _row(policy="analytic", scenario_id="0", kind="wall", outcome="stopped", success="True", steps="28"):
    return {"policy": policy, "scenario_id": scenario_id, "seed": str(1000000 + int(scenario_id)), "obstacle_kind": kind,
            "outcome": outcome, "is_success": success, "episode_steps": steps}


def test_the_outcome_comparison_names_each_changed_episode_and_count(script):
    frozen = [_row(), _row(scenario_id="1", kind="sliding", outcome="pushed_through"), _row("residual")]
    assert script.outcome_changes([dict(r) for r in frozen], frozen) == []
    assert script.outcome_changes([_row(steps="30"), *frozen[1:]], frozen) == []  # a step later is not a change
    moved = [_row(), _row(scenario_id="1", kind="sliding", outcome="collided", success="False"), _row("residual")]
    changes = script.outcome_changes(moved, frozen)
    assert len(changes) == 3 and "collided" in changes[0]
    assert "analytic on sliding: collided 0 -> 1" in changes and "analytic on sliding: pushed_through 1 -> 0" in changes
    assert script.outcome_changes(frozen[:2], frozen)[0] == "2 episodes, frozen 3"


def test_the_frozen_outcomes_cover_v0s_whole_evaluation(script):
    rows = script._rows(script.OUTCOMES_FILE)
    assert len(rows) == 900 and {r["policy"] for r in rows} == {"analytic", "residual", "no_arm"}
    assert sorted({int(r["scenario_id"]) for r in rows}) == list(range(300))


@pytest.mark.parametrize("env_id", ["LipmPush-v1", "LipmPush-v2", "LipmPush-v3"])
def test_v1_to_v3_are_as_frozen(script, env_id):
    expected = script.recorded_hash(env_id)
    if expected is None:
        pytest.skip(f"no {env_id} hash is recorded for MuJoCo {mujoco.__version__} on {script.cpu_kind()}")
    digest = script.fingerprint(script.EPISODES[env_id], env_id)
    assert digest == expected, f"{env_id}'s hash {digest} is not the one recorded: {expected}"


def test_every_registered_version_before_the_newest_is_frozen_with_a_hash(script):
    from lipm_push_env.envs.registration import VERSIONS

    assert set(script.KNOWN) == set(script.EPISODES) >= {"LipmPush-v0", "LipmPush-v1", "LipmPush-v2"}
    assert set(script.KNOWN) <= set(VERSIONS)


@pytest.mark.parametrize("env_id", ["LipmPush-v0", "LipmPush-v2"])
def test_a_hash_that_differs_from_the_recorded_one_fails_the_check(script, monkeypatch, capsys, env_id):
    monkeypatch.setattr(script, "fingerprint", lambda episodes, env_id: "0" * 64)
    monkeypatch.setattr(script, "recorded_hash", lambda env_id: "1" * 64)
    assert script.main(["--check", "--env-id", env_id]) == 1
    assert f"{env_id} changed" in capsys.readouterr().err


def test_without_a_recorded_hash_the_check_compares_the_outcomes(script, monkeypatch, capsys):
    monkeypatch.setattr(script, "fingerprint", lambda episodes, env_id: "0" * 64)
    monkeypatch.setattr(script, "recorded_hash", lambda env_id: None)
    calls = []
    monkeypatch.setattr(script, "check_outcomes", lambda workers=None: calls.append(workers) or 1)
    assert script.main(["--check"]) == 1 and calls == [None]
    assert script.main(["--check", "--env-id", "LipmPush-v1"]) == 2 and calls == [None]
    assert "no hash of LipmPush-v1 recorded" in capsys.readouterr().err
    monkeypatch.setattr(sys, "argv", ["env_fingerprint.py"])
    with pytest.raises(SystemExit):
        script.main(["--outcomes", "--env-id", "LipmPush-v1"])


def test_the_cpu_kind_is_read_from_the_model_name(script, monkeypatch):
    monkeypatch.setattr(script, "cpu_model", lambda: "AMD EPYC 9R14 96-Core Processor")
    assert script.cpu_kind() == "AMD EPYC"
    monkeypatch.setattr(script, "cpu_model", lambda: "Intel(R) Xeon(R) Platinum 8375C CPU @ 2.90GHz")
    assert script.cpu_kind() == "Intel Xeon"
    monkeypatch.setattr(script, "cpu_model", lambda: "Apple M3")
    assert script.cpu_kind() == "Apple M3"
