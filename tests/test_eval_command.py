"""``lipm-push eval`` on the real environment, and the residual policy shipped with the package."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from lipm_push_env import cli
from lipm_push_env.experiments.episodes import shipped_policy_dir
from lipm_push_env.experiments.training import load_policy


def test_shipped_policy_loads_with_its_statistics_and_acts():
    env = gym.make("lipm_push_env:LipmPush-v0")
    policy = load_policy(shipped_policy_dir(), env)
    assert policy.normalizer.obs_rms.count > 1000  # trained statistics, frozen
    assert not policy.normalizer.training
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        action = policy.predict(obs)
        assert action.shape == (2,) and env.action_space.contains(action.astype(np.float32))
        obs, *_ = env.step(action.astype(np.float32))
    with open(f"{shipped_policy_dir()}/run.json") as stream:
        assert json.load(stream)["env_id"] == "LipmPush-v0"


def test_a_tiny_evaluation_reports_the_episodes_it_ran(tmp_path):
    out = tmp_path / "eval"
    code = cli.main(["eval", "--env-id", "LipmPush-v0", "--episodes", "3", "--workers", "1", "--examples", "1", "--out-dir", str(out), "--no-progress"])
    assert code == 0
    with (out / "episodes.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 3 * 3
    assert {r["policy"] for r in rows} == {"analytic", "residual", "no_arm"}
    episodes = json.loads((out / "episodes.json").read_text())
    assert len(episodes) == 9
    report = (out / "report.md").read_text()
    for policy in ("analytic", "residual", "no_arm"):
        successes = sum(r["is_success"] in ("True", "true", "1") for r in rows if r["policy"] == policy)
        assert f"| {policy} | {successes} | 3 |" in report
    assert (out / "report.html").is_file()


def test_eval_without_a_model_says_so(tmp_path, capsys):
    assert cli.main(["eval", "--episodes", "4", "--model-dir", str(tmp_path), "--out-dir", str(tmp_path / "e")]) == 2
    assert f"lipm-push eval: error: {tmp_path} has no model: expected model.zip" in capsys.readouterr().err


def test_eval_defaults_to_the_newest_version_and_its_baselines(tmp_path):
    from lipm_push_env.envs.registration import NEWEST_ENV_ID, VERSIONS
    from lipm_push_env.experiments.episodes import SHIPPED_POLICIES, default_policies

    assert NEWEST_ENV_ID == list(VERSIONS)[-1] == "LipmPush-v3"
    out = tmp_path / "eval"
    assert cli.main(["eval", "--episodes", "8", "--workers", "1", "--examples", "0", "--out-dir", str(out), "--no-progress"]) == 0
    with open(out / "episodes.csv") as stream:
        assert {r["policy"] for r in csv.DictReader(stream)} == set(default_policies(NEWEST_ENV_ID))
    # The residual is among them once one is shipped for the env id (or a model is given).
    assert ("residual" in default_policies(NEWEST_ENV_ID)) == (NEWEST_ENV_ID in SHIPPED_POLICIES)
    assert "residual" in default_policies(NEWEST_ENV_ID, model_given=True)


def test_the_v1_evaluation_runs_the_shipped_residual_and_constant_by_default(tmp_path):
    from lipm_push_env.experiments.episodes import default_policies, shipped_constant

    assert default_policies("LipmPush-v1") == ["analytic", "residual", "no_arm", "constant"]
    with open(f"{shipped_policy_dir('LipmPush-v1')}/run.json") as stream:
        recorded = json.load(stream)
    assert recorded["env_id"] == "LipmPush-v1" and recorded["finished"] and recorded["config"]["env_kwargs"] == {}
    assert shipped_constant("LipmPush-v1")["action"] == [0.0, 0.0]  # the grid's best is the analytic controller
    out = tmp_path / "eval-v1"
    assert cli.main(["eval", "--env-id", "LipmPush-v1", "--episodes", "4", "--workers", "1", "--examples", "0",
                     "--out-dir", str(out), "--no-progress"]) == 0
    with open(out / "episodes.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert {r["policy"] for r in rows} == {"analytic", "residual", "no_arm", "constant"} and len(rows) == 16
    assert {r["obstacle_kind"] for r in rows} == {"wall", "sliding", "viscous", "board"}
    assert "safe (no collision, no fall)" in (out / "report.md").read_text()


def test_a_policys_identity_is_its_model_files_or_its_action(tmp_path):
    from lipm_push_env.experiments.episodes import policy_identities

    a, b = tmp_path / "a", tmp_path / "b"
    for where, content in ((a, b"one"), (b, b"two")):
        where.mkdir()
        (where / "model.zip").write_bytes(content)
        (where / "vecnormalize.pkl").write_bytes(b"stats")
    ids = policy_identities(["analytic", "residual", "grid-1"], "LipmPush-v1", {"residual": a}, {"grid-1": (0.25, 0.0)})
    assert ids["analytic"] == "LipmPush-v1 analytic" and ids["grid-1"] == "LipmPush-v1 constant [0.25, 0.0]"
    assert ids["residual"].startswith("LipmPush-v1 residual ") and len(ids["residual"].split()[-1]) == 64
    assert policy_identities(["residual"], "LipmPush-v1", {"residual": a}) == {"residual": ids["residual"]}
    assert policy_identities(["residual"], "LipmPush-v1", {"residual": b}) != {"residual": ids["residual"]}
    assert policy_identities(["constant"], "LipmPush-v1")["constant"] == "LipmPush-v1 constant [0.0, 0.0]"


def test_a_policy_trained_under_other_reward_weights_plays_the_same_task_but_not_another_env(tmp_path):
    import shutil

    from lipm_push_env.experiments import episodes
    from lipm_push_env.envs.rewards import REWARD_KWARGS

    assert {"stall_penalty", "timeout_penalty", "collision_penalty", "success_reward"} <= set(REWARD_KWARGS)
    source = Path(shipped_policy_dir("LipmPush-v1"))
    env = episodes.make("LipmPush-v1")
    for name, kwargs, plays in (
        ("reward", {"stall_penalty": 10.0, "timeout_penalty": 10.0}, True),
        ("direct", {"action_mode": "direct"}, False),
    ):
        where = tmp_path / name
        shutil.copytree(source, where)
        record = json.loads((where / "run.json").read_text())
        record["config"]["env_kwargs"] = kwargs
        (where / "run.json").write_text(json.dumps(record))
        if plays:
            act = episodes.trained_policy(where, env, "LipmPush-v1", {})
            assert act(env.reset(seed=0)[0]).shape == (2,)
        else:
            with pytest.raises(ValueError, match=r"was trained on LipmPush-v1 with env_kwargs \{'action_mode': 'direct'\}"):
                episodes.trained_policy(where, env, "LipmPush-v1", {})
    env.close()


def test_env_kwargs_reach_every_episode_and_bad_ones_are_named(tmp_path, capsys):
    out = tmp_path / "short"
    assert cli.main(["eval", "--env-id", "LipmPush-v2", "--episodes", "4", "--policies", "analytic", "--workers", "1",
                     "--examples", "0", "--no-progress", "--out-dir", str(out), "--env-kwarg", "time_limit_steps=12"]) == 0
    import csv

    with open(out / "episodes.csv", newline="", encoding="utf-8") as handle:
        steps = [int(row["episode_steps"]) for row in csv.DictReader(handle)]
    assert steps and max(steps) <= 12
    for option, message in (("bogus=1", "unknown argument(s) 'bogus'"), ("time_limit_steps=0", "time_limit_steps must be >= 1"),
                            ("time_limit_steps", "--env-kwarg takes NAME=VALUE")):
        assert cli.main(["eval", "--env-id", "LipmPush-v2", "--episodes", "4", "--out-dir", str(tmp_path / "bad"), "--env-kwarg", option]) == 2
        assert message in capsys.readouterr().err


def test_env_kwarg_values_are_numbers_json_groups_or_text():
    from lipm_push_env.experiments.episodes import env_kwargs_of

    assert env_kwargs_of(["a=3", "b=0.5", "c=text", 'push={"tare": true, "noise_sigmas": 4}']) == (
        ("a", 3), ("b", 0.5), ("c", "text"), ("push", {"tare": True, "noise_sigmas": 4}))
    with pytest.raises(ValueError, match="is not valid JSON"):
        env_kwargs_of(["push={tare: 1}"])


def test_the_constant_policy_plays_the_action_of_a_given_file(tmp_path, capsys):
    import csv
    import json

    found = tmp_path / "tune.json"
    found.write_text(json.dumps({"action": [0.0, 0.0, 1.0, 0.0]}), encoding="utf-8")
    common = ["--env-id", "LipmPush-v2", "--episodes", "4", "--workers", "1", "--examples", "0", "--no-progress"]
    assert cli.main(["eval", *common, "--policies", "constant", "--constant", str(found), "--out-dir", str(tmp_path / "a")]) == 0
    (tmp_path / "zero.json").write_text(json.dumps({"action": [0.0, 0.0, 0.0, 0.0]}), encoding="utf-8")
    assert cli.main(["eval", *common, "--policies", "constant", "analytic", "--constant", str(tmp_path / "zero.json"),
                     "--out-dir", str(tmp_path / "b")]) == 0
    with open(tmp_path / "b" / "episodes.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    by = {(r["policy"], r["seed"]): r for r in rows}
    assert all(by[("constant", s)]["outcome"] == by[("analytic", s)]["outcome"] for p, s in by if p == "analytic")
    assert cli.main(["eval", *common, "--policies", "constant", "--constant", str(tmp_path / "missing.json"), "--out-dir", str(tmp_path / "c")]) == 2
    assert re.search("--constant .*missing.json", capsys.readouterr().err)
