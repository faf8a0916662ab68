"""rl-baselines3-zoo as a second client of the packaged hyperparameters: it builds the same PPO model
as ``lipm-push train`` from every entry (and the same SAC model from every entry of ``sac.yaml``), and
trains LipmPush-v1, -v2 and -v3 from the file as is.

rl-zoo3 patches Gymnasium's TimeLimit when imported, so it runs in subprocesses only, never in the
test process: this file's ``__main__`` builds rl-zoo3's models, ``python -m rl_zoo3.train`` trains.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

if importlib.util.find_spec("rl_zoo3") is None:
    pytest.skip("rl-zoo3 is not installed (pip install '.[zoo]' or '.[dev]')", allow_module_level=True)

from stable_baselines3 import PPO, SAC

from lipm_push_env import cli
from lipm_push_env.experiments import training
from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATH, DEFAULT_CONFIG_PATHS, PPO_ARGS, TrainConfig, load_config

with DEFAULT_CONFIG_PATH.open() as _stream:
    ENV_IDS = sorted(yaml.safe_load(_stream))
with DEFAULT_CONFIG_PATHS["sac"].open() as _stream:
    SAC_ENV_IDS = sorted(yaml.safe_load(_stream))
ZOO_RECORD = "zoo.json"


def zoo_models(config_path: Path, out: Path, algo: str = "ppo") -> None:
    """rl-zoo3's ``algo`` model of every entry of ``config_path``, seed 0, as its training starts (the entry's
    callbacks have had their start-of-training call), saved as ``out/<env id>.zip``; what rl-zoo3
    made of the rest of the entry in ``out/zoo.json``."""
    from rl_zoo3.exp_manager import ExperimentManager
    from stable_baselines3.common.callbacks import CallbackList

    torch.set_num_threads(training.TORCH_THREADS)
    record = {}
    with config_path.open() as stream:
        env_ids = sorted(yaml.safe_load(stream))
    for env_id in env_ids:
        manager = ExperimentManager(
            argparse.Namespace(), algo, env_id, str(out / "logs"), eval_freq=-1, seed=0, verbose=0, device="cpu", config=str(config_path)
        )
        model, _ = manager.setup_experiment()
        callbacks = CallbackList(manager.callbacks)
        callbacks.init_callback(model)
        callbacks.on_training_start({}, {})
        model.save(out / f"{env_id}.zip")
        normalizer = model.get_vec_normalize_env()
        record[env_id] = {
            "n_timesteps": manager.n_timesteps,
            "env_kwargs": manager.env_kwargs,
            "norm_obs": normalizer is not None and normalizer.norm_obs,
            "norm_reward": normalizer is not None and normalizer.norm_reward,
            "normalize_gamma": normalizer.gamma if normalizer is not None else None,
            "callback": [f"{type(c).__module__}.{type(c).__qualname__}" for c in manager.callbacks],
        }
        model.env.close()
    (out / ZOO_RECORD).write_text(json.dumps(record))


def run(command: list[str], cwd: Path) -> None:
    result = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"{command} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"


def fresh_model(config: TrainConfig):
    """``lipm-push train``'s model before its first step, seed 0, on the thread count of training
    (orthogonal initialisation rounds differently on more threads)."""
    torch.set_num_threads(training.TORCH_THREADS)
    env = training.build_vec_env(config, seed=0)
    try:
        return training.build_model(config, env, seed=0, tensorboard_log=None)
    finally:
        env.close()


def assert_same_policy(a: PPO, b: PPO) -> None:
    first, second = a.policy.state_dict(), b.policy.state_dict()
    assert first.keys() == second.keys()
    for name in first:
        assert torch.equal(first[name], second[name]), name


def hyperparameters(model: PPO) -> dict[str, float]:
    """PPO's arguments as the model holds them (rates and clips as the schedules' initial values)."""
    values = {name: getattr(model, name) for name in PPO_ARGS if name not in ("learning_rate", "clip_range")}
    return {**values, "learning_rate": model.lr_schedule(1.0), "clip_range": model.clip_range(1.0), "n_envs": model.n_envs}


@pytest.fixture(scope="module")
def zoo_built(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("zoo_models")
    run([sys.executable, __file__, str(DEFAULT_CONFIG_PATH), str(out)], cwd=out)
    return out


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_rl_zoo3_builds_the_model_lipm_push_train_builds_from_every_entry(zoo_built, env_id):
    config = load_config(DEFAULT_CONFIG_PATH, env_id)
    zoo = PPO.load(zoo_built / f"{env_id}.zip", device="cpu")
    ours = fresh_model(config)
    # Same weights, the action head zeroed by the entry's callback in both, the same hyperparameters.
    assert_same_policy(zoo, ours)
    np.testing.assert_array_equal(zoo.policy.action_net.weight.detach().numpy(), 0.0)
    assert hyperparameters(zoo) == hyperparameters(ours)
    assert type(zoo.policy) is type(ours.policy) and zoo.policy.ortho_init == ours.policy.ortho_init
    record = json.loads((zoo_built / ZOO_RECORD).read_text())[env_id]
    assert record == {
        "n_timesteps": config.n_timesteps,
        "env_kwargs": config.env_kwargs,
        "norm_obs": config.normalize_obs,
        "norm_reward": config.normalize_reward,
        "normalize_gamma": config.gamma,
        "callback": list(config.callback),
    }


@pytest.fixture(scope="module")
def zoo_built_sac(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("zoo_sac_models")
    run([sys.executable, __file__, str(DEFAULT_CONFIG_PATHS["sac"]), str(out), "sac"], cwd=out)
    return out


@pytest.mark.parametrize("env_id", SAC_ENV_IDS)
def test_rl_zoo3_builds_the_sac_model_lipm_push_train_builds_from_every_entry(zoo_built_sac, env_id):
    config = load_config(DEFAULT_CONFIG_PATHS["sac"], env_id, "sac")
    zoo = SAC.load(zoo_built_sac / f"{env_id}.zip", device="cpu")
    ours = fresh_model(config)
    # Same weights, the actor's mean layer zeroed by the entry's callback in both (and its log-std
    # layer set where the entry gives log_std), the same hyperparameters.
    assert_same_policy(zoo, ours)
    np.testing.assert_array_equal(zoo.policy.actor.mu.weight.detach().numpy(), 0.0)
    if config.action_log_std:
        np.testing.assert_allclose(zoo.policy.actor.log_std.bias.detach().numpy(), config.action_log_std, rtol=1e-6)
    for name in ("buffer_size", "learning_starts", "batch_size", "tau", "gamma", "gradient_steps"):
        assert getattr(zoo, name) == getattr(ours, name) == getattr(config, name), name
    assert zoo.train_freq == ours.train_freq and zoo.lr_schedule(1.0) == ours.lr_schedule(1.0)
    assert zoo.ent_coef == ours.ent_coef == config.ent_coef
    record = json.loads((zoo_built_sac / ZOO_RECORD).read_text())[env_id]
    assert (record["n_timesteps"], record["norm_obs"], record["callback"]) == (config.n_timesteps, config.normalize_obs, list(config.callback))


MODULE = "lipm_push_env.hyperparams"
"""The packaged hyperparameters as rl-zoo3's ``-conf`` takes a module: no path into a checkout."""


def test_the_hyperparameter_module_is_the_packaged_file_as_zoo_reads_it():
    assert importlib.import_module(MODULE).hyperparams == yaml.safe_load(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))


@pytest.mark.parametrize(
    ("env_id", "conf"),
    [("LipmPush-v1", str(DEFAULT_CONFIG_PATH)), ("LipmPush-v2", str(DEFAULT_CONFIG_PATH)), ("LipmPush-v2", MODULE), ("LipmPush-v3", MODULE)],
)
def test_rl_zoo3_trains_the_task_versions_from_the_packaged_file_and_eval_reads_the_run(tmp_path, env_id, conf):
    config = load_config(DEFAULT_CONFIG_PATH, env_id)
    rollout = config.n_steps * config.n_envs
    # -n 300: one rollout (PPO rounds up) and its update. rl-zoo3's checkpoint every `rollout` env
    # steps saves as the first rollout ends, before the update: the weights training started from.
    run(
        [
            *(sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", env_id),
            *("--gym-packages", "lipm_push_env", "-conf", conf, "-n", "300"),
            *("--log-folder", str(tmp_path), "--seed", "0", "--eval-freq", "-1", "--save-freq", str(rollout)),
            *("--num-threads", str(training.TORCH_THREADS), "--device", "cpu", "--verbose", "0"),
        ],
        cwd=tmp_path,
    )
    run_dir = tmp_path / "ppo" / f"{env_id}_1"
    assert (run_dir / env_id / "vecnormalize.pkl").is_file()
    final = PPO.load(run_dir / f"{env_id}.zip", device="cpu")
    start = PPO.load(run_dir / f"rl_model_{rollout}_steps.zip", device="cpu")
    assert (start.num_timesteps, start._n_updates) == (rollout, 0)
    assert_same_policy(start, fresh_model(config))
    np.testing.assert_array_equal(start.policy.action_net.bias.detach().numpy(), 0.0)
    # The update that followed moved the zeroed head: it learns.
    assert final.num_timesteps == rollout and final._n_updates == config.n_epochs
    assert np.abs(final.policy.action_net.weight.detach().numpy()).max() > 0
    # lipm-push eval takes the run folder as zoo left it: the final model, its statistics, the env id of args.yml.
    out = tmp_path / "eval"
    kinds = 8 if env_id == "LipmPush-v3" else 4  # an evaluation plays every obstacle kind at least once
    assert cli.main(["eval", "--model-dir", str(run_dir), "--policies", "residual", "--episodes", str(kinds), "--workers", "1",
                     "--examples", "0", "--no-progress", "--out-dir", str(out)]) == 0
    assert json.loads((out / "policies.json").read_text())["residual"].startswith(f"{env_id} residual ")


if __name__ == "__main__":
    zoo_models(Path(sys.argv[1]), Path(sys.argv[2]), *sys.argv[3:4])
