"""``lipm-push eval`` on any stable-baselines3 model: a plain save with or without VecNormalize, the
path of its .zip, an rl-zoo3 run folder, a ``lipm-push train`` folder; the env id from what the run
recorded; a model of other spaces named in one line."""

from __future__ import annotations

import csv
import json
import shutil
from collections import OrderedDict
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import A2C, PPO, SAC, TD3
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

from lipm_push_env import cli
from lipm_push_env.experiments.episodes import policy_identities, shipped_policy_dir
from lipm_push_env.experiments.models import find_model
from lipm_push_env.experiments.training import load_policy

QUICK_EVAL = ["--episodes", "4", "--workers", "1", "--examples", "0", "--no-progress"]


@pytest.fixture(scope="module")
def saves(tmp_path_factory) -> Path:
    """A tiny PPO trained on LipmPush-v2 (two rollouts of 64 steps) as a user of stable-baselines3
    saves it: ``plain/ppo_lipm.zip`` alone, and ``normalized/ppo_lipm.zip`` with the
    ``vec_normalize.pkl`` of the VecNormalize it was trained in."""
    root = tmp_path_factory.mktemp("saves")
    for name, normalize in (("plain", False), ("normalized", True)):
        venv = make_vec_env("LipmPush-v2", n_envs=1, seed=0)
        venv = VecNormalize(venv) if normalize else venv
        model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
        model.learn(128)
        (root / name).mkdir()
        model.save(root / name / "ppo_lipm")
        if normalize:
            venv.save(str(root / name / "vec_normalize.pkl"))
        venv.close()
    return root


def rows(out: Path) -> list[dict[str, str]]:
    with open(out / "episodes.csv", newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def identities(out: Path) -> dict[str, str]:
    return json.loads((out / "policies.json").read_text(encoding="utf-8"))


def test_a_plain_save_is_evaluated_beside_the_baselines_without_naming_policies(saves, tmp_path):
    out = tmp_path / "eval"
    assert cli.main(["eval", "--model-dir", str(saves / "plain"), "--env-id", "LipmPush-v2", *QUICK_EVAL, "--out-dir", str(out)]) == 0
    policies = {r["policy"] for r in rows(out)}
    assert {"analytic", "residual", "no_arm", "identify"} <= policies
    assert identities(out)["residual"].startswith("LipmPush-v2 residual ")
    source = find_model(saves / "plain")
    assert (source.model_path.name, source.vecnormalize_path, source.algo, source.env_id) == ("ppo_lipm.zip", None, "ppo", None)
    assert load_policy(source).normalizer is None


def test_the_path_of_a_zip_finds_the_statistics_saved_beside_it(saves, tmp_path):
    source = find_model(saves / "normalized" / "ppo_lipm.zip")
    assert source.vecnormalize_path == saves / "normalized" / "vec_normalize.pkl"
    env = gym.make("LipmPush-v2")
    policy = load_policy(source, env)
    assert policy.normalizer is not None and not policy.normalizer.training
    obs, _ = env.reset(seed=1)
    raw, _ = policy.model.predict(obs, deterministic=True)
    assert not np.array_equal(policy.predict(obs), raw)  # the statistics are applied
    out = tmp_path / "eval"
    assert cli.main(["eval", "--model-dir", str(source.model_path), "--env-id", "LipmPush-v2", "--policies", "residual", *QUICK_EVAL, "--out-dir", str(out)]) == 0
    assert len(rows(out)) == 4
    # The identity is of both files: the same model with its statistics is another policy than without.
    shutil.copytree(saves / "normalized", tmp_path / "copy")
    (tmp_path / "copy" / "vec_normalize.pkl").unlink()
    assert policy_identities(["residual"], "LipmPush-v2", {"residual": tmp_path / "copy"}) != {"residual": identities(out)["residual"]}


def test_a_model_of_other_spaces_is_named_in_one_line(saves, tmp_path, capsys):
    code = cli.main(["eval", "--model-dir", str(saves / "plain"), "--env-id", "LipmPush-v1", *QUICK_EVAL, "--out-dir", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and err == "lipm-push eval: error: the model expects 31 observations, LipmPush-v1 gives 27\n"
    # A v1 model saved without a record, evaluated on the default (newest) version: the error says how to name its env.
    shutil.copy(Path(shipped_policy_dir("LipmPush-v1")) / "model.zip", tmp_path / "v1.zip")
    assert cli.main(["eval", "--model-dir", str(tmp_path / "v1.zip"), *QUICK_EVAL, "--out-dir", str(tmp_path / "e")]) == 2
    assert capsys.readouterr().err == ("lipm-push eval: error: the model expects 27 observations, LipmPush-v3 gives 33 "
                                       "(nothing beside the model records its env: name it with --env-id)\n")


def zoo_run(log: Path, env_id: str, source: Path) -> Path:
    """A folder laid out as ``python -m rl_zoo3.train --algo ppo --env ENV_ID`` leaves it (rl-zoo3
    2.9: exp_manager's save_trained_model and _save_config), with ``source``'s model and statistics."""
    run_dir = log / "ppo" / f"{env_id}_1"
    params = run_dir / env_id
    params.mkdir(parents=True)
    shutil.copy(source / "model.zip", run_dir / f"{env_id}.zip")
    shutil.copy(source / "vecnormalize.pkl", params / "vecnormalize.pkl")
    args = OrderedDict([("algo", "ppo"), ("env", env_id), ("env_kwargs", None), ("seed", 0), ("n_timesteps", 300)])
    config = OrderedDict([("env_kwargs", {}), ("n_envs", 2), ("normalize", True), ("policy", "MlpPolicy")])
    (params / "args.yml").write_text(yaml.dump(args), encoding="utf-8")
    (params / "config.yml").write_text(yaml.dump(config), encoding="utf-8")
    return run_dir


def test_an_rl_zoo3_run_folder_gives_its_model_statistics_and_env_id(tmp_path):
    run_dir = zoo_run(tmp_path / "logs", "LipmPush-v1", Path(shipped_policy_dir("LipmPush-v1")))
    assert "!!python/object/apply:collections.OrderedDict" in (run_dir / "LipmPush-v1" / "args.yml").read_text()
    source = find_model(run_dir)
    assert source.model_path == run_dir / "LipmPush-v1.zip"
    assert source.vecnormalize_path == run_dir / "LipmPush-v1" / "vecnormalize.pkl"
    assert (source.algo, source.env_id, source.env_kwargs) == ("ppo", "LipmPush-v1", {})
    # best_model.zip (zoo's evaluation callback) shares the run's statistics.
    shutil.copy(source.model_path, run_dir / "best_model.zip")
    assert find_model(run_dir / "best_model.zip").vecnormalize_path == source.vecnormalize_path
    out = tmp_path / "eval"
    assert cli.main(["eval", "--model-dir", str(run_dir), "--policies", "residual", *QUICK_EVAL, "--out-dir", str(out)]) == 0
    assert identities(out)["residual"].startswith("LipmPush-v1 residual ")  # the env id of args.yml, not the newest
    assert {r["obstacle_kind"] for r in rows(out)} == {"wall", "sliding", "viscous", "board"}


def test_the_env_id_is_the_one_run_json_recorded(tmp_path):
    out = tmp_path / "eval"
    assert cli.main(["eval", "--model-dir", shipped_policy_dir("LipmPush-v1"), "--policies", "residual", *QUICK_EVAL, "--out-dir", str(out)]) == 0
    assert identities(out)["residual"].startswith("LipmPush-v1 residual ")
    assert cli.main(["eval", "--model-dir", shipped_policy_dir("LipmPush-v1"), "--env-id", "LipmPush-v2", "--policies", "residual",
                     *QUICK_EVAL, "--out-dir", str(tmp_path / "other")]) == 2


@pytest.mark.parametrize("algo", [A2C, PPO, SAC, TD3])
def test_the_algorithm_is_the_one_the_zip_implies(tmp_path, algo):
    algo("MlpPolicy", "Pendulum-v1", device="cpu", seed=0).save(tmp_path / "agent")
    source = find_model(tmp_path / "agent.zip")
    assert source.algo == algo.__name__.lower()
    policy = load_policy(source, gym.make("Pendulum-v1"))
    assert type(policy.model) is algo and policy.predict(np.zeros(3)).shape == (1,)


def test_what_is_not_a_model_is_named(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    for path, message in (
        (tmp_path / "missing", "does not exist"),
        (tmp_path / "notes.txt", "is not a stable-baselines3 model: a model is a .zip file"),
        (tmp_path, "has no model: expected model.zip"),
    ):
        with pytest.raises(ValueError, match=message):
            find_model(path)
    (tmp_path / "a.zip").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="a.zip is not a stable-baselines3 model"):
        find_model(tmp_path)
    (tmp_path / "b.zip").write_bytes(b"")
    with pytest.raises(ValueError, match=r"several models \(a.zip, b.zip\): give the path of one"):
        find_model(tmp_path)
