"""The PPO config: the shipped YAML's entries, its mapping onto TrainConfig, overrides, errors naming key and file."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
import yaml

import lipm_push_env
from lipm_push_env.train_config import DEFAULT_CONFIG_PATH, TrainConfig, load_config

ENV_ID = "Pendulum-v1"
CONFIG = load_config(DEFAULT_CONFIG_PATH, ENV_ID)
QUICK = CONFIG.quick()


def test_the_default_config_ships_inside_the_package():
    assert DEFAULT_CONFIG_PATH.is_file()
    assert DEFAULT_CONFIG_PATH.parent.parent == Path(lipm_push_env.__file__).parent


@pytest.mark.parametrize("env_id", ["LipmPush-v0", ENV_ID])
def test_shipped_entries_start_the_residual_at_zero(env_id):
    config = load_config(DEFAULT_CONFIG_PATH, env_id)
    # The residual starts at exactly zero and explores little: std exp(log_std_init) around exp(-2).
    assert config.zero_init_action and -2.5 <= config.log_std_init <= -1.5
    assert config.normalize_obs and config.normalize_reward and config.env_kwargs == {}
    assert config.batch_size <= config.n_steps * config.n_envs


def test_policy_kwargs_come_from_the_yaml_mapping():
    config = load_config(DEFAULT_CONFIG_PATH, "LipmPush-v0")
    kwargs = config.policy_kwargs()
    assert kwargs["net_arch"] == {"pi": list(config.net_arch_pi), "vf": list(config.net_arch_vf)}
    with open(DEFAULT_CONFIG_PATH) as stream:
        written = yaml.safe_load(stream)["LipmPush-v0"]["policy_kwargs"]["log_std_init"]
    assert kwargs["activation_fn"] is torch.nn.Tanh and kwargs["log_std_init"] == written


def test_config_survives_its_json_round_trip():
    assert TrainConfig.from_json(QUICK.as_json()) == QUICK


def test_overrides_replace_yaml_values_and_none_keeps_them():
    config = load_config(DEFAULT_CONFIG_PATH, ENV_ID, n_envs=3, n_timesteps=None, vec_env="subproc")
    assert (config.n_envs, config.vec_env, config.n_timesteps) == (3, "subproc", CONFIG.n_timesteps)


def write_config(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "ppo.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("n_step: 64", "unknown key 'n_step'"),
        ("policy_kwargs: {log_std: -2.0}", r"policy_kwargs: unknown key 'log_std'"),
        ("normalize: {observations: true}", r"normalize: unknown key 'observations'"),
        ("policy_kwargs: {net_arch: {pi: [64]}}", r"net_arch.vf must be a list"),
        ("policy_kwargs: {net_arch: [64, 0]}", r"net_arch_pi must be >= 1"),
        ("policy_kwargs: {activation_fn: torch.nn.Tanh}", "activation_fn must be one of"),
        ("vec_env: threads", "vec_env must be one of"),
        ("learning_rate: 3e-4", "learning_rate must be a number, got '3e-4'"),
        ("n_steps: 64.0", "n_steps must be an integer"),
        ("zero_init_action: 1", "zero_init_action must be true or false"),
        ("n_steps: 16\n  batch_size: 64", r"batch_size \(64\) must be <= n_steps \* n_envs \(16\)"),
        ("gamma: 1.5", "gamma must be <= 1"),
        ("env_kwargs: [1]", "env_kwargs must be a mapping"),
    ],
)
def test_bad_entries_name_the_key_and_the_file(tmp_path, entry, message):
    path = write_config(tmp_path, f"{ENV_ID}:\n  {entry}\n")
    with pytest.raises(ValueError, match=message) as error:
        load_config(path, ENV_ID)
    assert str(path) in str(error.value)


def test_missing_file_or_env_id_and_bad_overrides_raise(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_config(tmp_path / "none.yaml", ENV_ID)
    with pytest.raises(ValueError, match=r"no entry for env id 'CartPole-v1' \(entries: LipmPush-v0, Pendulum-v1\)"):
        load_config(DEFAULT_CONFIG_PATH, "CartPole-v1")
    with pytest.raises(ValueError, match="vec_env must be one of"):
        load_config(DEFAULT_CONFIG_PATH, ENV_ID, vec_env="process")
    with pytest.raises(ValueError, match="entries: none"):
        load_config(write_config(tmp_path, "- a list\n"), ENV_ID)
