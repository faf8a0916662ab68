"""The PPO config: the shipped file's entries in rl-zoo3's syntax, read without evaluating anything,
its mapping onto TrainConfig, overrides, the run.json of the shipped policy, errors naming key and file."""

from __future__ import annotations

import inspect
import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3.common.vec_env import VecNormalize

import lipm_push_env
from lipm_push_env.experiments.episodes import shipped_policy_dir
from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATH, ZERO_INIT_ACTION_HEAD, TrainConfig, load_config

ENV_ID = "Pendulum-v1"
CONFIG = load_config(DEFAULT_CONFIG_PATH, ENV_ID)
QUICK = CONFIG.quick()
with DEFAULT_CONFIG_PATH.open() as _stream:
    ENTRIES = yaml.safe_load(_stream)


def test_the_default_config_ships_inside_the_package():
    assert DEFAULT_CONFIG_PATH.is_file()
    assert DEFAULT_CONFIG_PATH.parent.parent == Path(lipm_push_env.__file__).parent
    assert sorted(ENTRIES) == ["LipmPush-v0", "LipmPush-v1", "LipmPush-v2", "LipmPush-v3", ENV_ID]


@pytest.mark.parametrize("env_id", sorted(ENTRIES))
def test_shipped_entries_start_the_residual_at_zero(env_id):
    config = load_config(DEFAULT_CONFIG_PATH, env_id)
    # The residual starts at exactly zero and explores little: std exp(log_std_init) around exp(-2).
    assert config.callback == (ZERO_INIT_ACTION_HEAD,) and -2.5 <= config.log_std_init <= -1.5
    assert config.normalize_obs and config.normalize_reward and config.env_kwargs == {}
    assert config.batch_size <= config.n_steps * config.n_envs


@pytest.mark.parametrize("env_id", sorted(ENTRIES))
def test_policy_kwargs_are_what_rl_zoo3s_eval_of_the_string_gives(env_id):
    # The oracle: rl-zoo3 evaluates the string with torch.nn imported as nn (our own file, so eval is safe here).
    zoo = eval(ENTRIES[env_id]["policy_kwargs"], {"__builtins__": {"dict": dict}, "nn": torch.nn})
    kwargs = load_config(DEFAULT_CONFIG_PATH, env_id).policy_kwargs()
    arch = zoo.pop("net_arch")
    assert kwargs.pop("net_arch") == (arch if isinstance(arch, dict) else {"pi": arch, "vf": arch})
    assert zoo == {key: kwargs[key] for key in zoo}
    assert kwargs["activation_fn"] is torch.nn.Tanh


def test_lipm_push_v1_is_v0s_hyperparameters_with_less_exploration_noise_least_on_l_stop():
    v0 = load_config(DEFAULT_CONFIG_PATH, "LipmPush-v0")
    expected = v0.replace(env_id="LipmPush-v1", n_timesteps=400_000, log_std_init=-2.3, action_log_std=(-2.3, -4.6))
    assert load_config(DEFAULT_CONFIG_PATH, "LipmPush-v1") == expected
    v2 = v0.replace(env_id="LipmPush-v2", n_timesteps=400_000, log_std_init=-2.3, action_log_std=(-2.3, -4.6, -0.7, -2.3))
    assert load_config(DEFAULT_CONFIG_PATH, "LipmPush-v2") == v2


def test_a_fresh_model_explores_with_the_entrys_log_std_per_action_entry():
    from lipm_push_env.experiments import training

    config = load_config(DEFAULT_CONFIG_PATH, "LipmPush-v1").quick()
    env = training.build_vec_env(config, seed=0)
    try:
        model = training.build_model(config, env, seed=0, tensorboard_log=None)
    finally:
        env.close()
    assert model.policy.log_std.detach().numpy().tolist() == pytest.approx([-2.3, -4.6])
    assert not model.policy.action_net.bias.detach().numpy().any()  # and the head still starts at zero
    with pytest.raises(ValueError, match="log_std has 3 entries, the action 2"):
        bad = training.ZeroInitActionHead(log_std=[-1.0, -1.0, -1.0])
        bad.init_callback(model)
        bad.on_training_start(locals_={}, globals_={})
    with pytest.raises(ValueError, match="log_std must be finite"):
        training.ZeroInitActionHead(log_std=[float("nan"), 0.0])
    with pytest.raises(ValueError, match="action_log_std needs the callback"):
        config.replace(callback=())


def test_under_gsde_each_entrys_log_std_is_the_std_at_features_of_unit_rms():
    from lipm_push_env.experiments import training

    config = load_config(DEFAULT_CONFIG_PATH, "LipmPush-v1").quick().replace(use_sde=True, sde_sample_freq=4)
    env = training.build_vec_env(config, seed=0)
    try:
        model = training.build_model(config, env, seed=0, tensorboard_log=None)
        obs = env.reset()
    finally:
        env.close()
    policy = model.policy
    assert model.use_sde and model.sde_sample_freq == 4 and policy.log_std.shape == (64, 2)
    np.testing.assert_allclose(policy.log_std.detach().numpy(), np.tile([-2.3, -4.6], (64, 1)) - 0.5 * np.log(64), rtol=1e-6)
    assert not policy.action_net.weight.detach().numpy().any()
    with torch.no_grad():
        observation = torch.as_tensor(obs, dtype=torch.float32)
        std = policy.get_distribution(observation).distribution.stddev.numpy()
        features = policy.mlp_extractor.forward_actor(policy.extract_features(observation, policy.pi_features_extractor)).numpy()
    # Independently: sqrt(sum_i f_i^2 sigma_ij^2 + eps) with sigma_ij = exp(log_std[j]) / sqrt(F), i.e.
    # exp(log_std[j]) * RMS(f) under SB3's variance floor eps (1e-6).
    rms = np.sqrt(np.mean(features**2, axis=1, keepdims=True))
    np.testing.assert_allclose(std, np.sqrt((rms * np.exp([-2.3, -4.6])) ** 2 + policy.action_dist.epsilon), rtol=1e-5)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], 0.0)


def test_the_shipped_policys_recorded_config_is_the_v0_entry():
    # run.json predates rl-zoo3's syntax (zero_init_action: true, activation "tanh"); it still reads,
    # as what the file's v0 entry gives today, so the shipped policy is reproducible from the file.
    recorded = json.loads((Path(shipped_policy_dir()) / "run.json").read_text())["config"]
    assert recorded["zero_init_action"] is True and recorded["activation_fn"] == "tanh"
    assert TrainConfig.from_json(recorded) == load_config(DEFAULT_CONFIG_PATH, "LipmPush-v0")
    assert TrainConfig.from_json({**recorded, "zero_init_action": False}).callback == ()


def test_config_survives_its_json_round_trip():
    assert TrainConfig.from_json(QUICK.as_json()) == QUICK


def test_overrides_replace_yaml_values_and_none_keeps_them():
    config = load_config(DEFAULT_CONFIG_PATH, ENV_ID, n_envs=3, n_timesteps=None, vec_env="subproc", checkpoint_freq=7)
    assert (config.n_envs, config.vec_env, config.n_timesteps) == (3, "subproc", CONFIG.n_timesteps)
    assert config.checkpoint_freq == 7 and CONFIG.checkpoint_freq == TrainConfig.checkpoint_freq


def write_config(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "ppo.yaml"
    path.write_text(text)
    return path


def load_entry(tmp_path: Path, entry: str) -> TrainConfig:
    return load_config(write_config(tmp_path, f"{ENV_ID}:\n  {entry}\n"), ENV_ID)


VEC_NORMALIZE_DEFAULTS = {name: inspect.signature(VecNormalize).parameters[name].default for name in ("norm_obs", "norm_reward")}


@pytest.mark.parametrize(
    ("entry", "norm_obs", "norm_reward"),
    [
        ("normalize: true", True, True),
        ("normalize: false", False, False),
        ("normalize: \"{'norm_obs': True, 'norm_reward': False}\"", True, False),
        ('normalize: "dict(norm_obs=False)"', False, VEC_NORMALIZE_DEFAULTS["norm_reward"]),
        ("normalize: {norm_reward: false}", VEC_NORMALIZE_DEFAULTS["norm_obs"], False),
    ],
)
def test_normalize_reads_rl_zoo3s_forms_with_vecnormalizes_defaults(tmp_path, entry, norm_obs, norm_reward):
    config = load_entry(tmp_path, entry)
    assert (config.normalize_obs, config.normalize_reward) == (norm_obs, norm_reward)


@pytest.mark.parametrize(
    ("entry", "fields"),
    [
        ('policy_kwargs: "dict(net_arch=[32], activation_fn=nn.ReLU)"', {"net_arch_pi": (32,), "activation_fn": "nn.ReLU"}),
        ("policy_kwargs: \"{'log_std_init': -0.5, 'ortho_init': False}\"", {"log_std_init": -0.5, "ortho_init": False}),
        ("policy_kwargs: {net_arch: {pi: [8], vf: [16, 16]}}", {"net_arch_pi": (8,), "net_arch_vf": (16, 16)}),
        ("callback: [lipm_push_env.experiments.training.ZeroInitActionHead]", {"callback": (ZERO_INIT_ACTION_HEAD,)}),
        (
            "callback:\n    - lipm_push_env.experiments.training.ZeroInitActionHead:\n        log_std: [-1.0, -3.0]",
            {"callback": (ZERO_INIT_ACTION_HEAD,), "action_log_std": (-1.0, -3.0)},
        ),
        ("n_steps: 64", {"callback": (), "use_sde": False, "sde_sample_freq": -1}),
        ("use_sde: true\n  sde_sample_freq: 8", {"use_sde": True, "sde_sample_freq": 8}),
    ],
)
def test_other_forms_rl_zoo3_accepts_read_as_it_reads_them(tmp_path, entry, fields):
    config = load_entry(tmp_path, entry)
    assert {name: getattr(config, name) for name in fields} == fields


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("n_step: 64", "unknown key 'n_step'"),
        ("vec_env: subproc", "unknown key 'vec_env' .*--vec-env on the command line"),
        ("checkpoint_freq: 1000", "unknown key 'checkpoint_freq' .*--checkpoint-freq"),
        ("zero_init_action: true", "name lipm_push_env.experiments.training.ZeroInitActionHead under callback"),
        ('policy_kwargs: "dict(log_std=-2.0)"', r"policy_kwargs: unknown key 'log_std'"),
        ("policy_kwargs: \"__import__('os').system('x')\"", r"policy_kwargs: \"__import__\('os'\).system\('x'\)\" is not allowed"),
        ('policy_kwargs: "dict(activation_fn=nn.Sigmoid)"', r"unknown name 'nn.Sigmoid' \(allowed names: nn.Tanh, "),
        ('policy_kwargs: "dict(activation_fn=torch.nn.Tanh)"', "unknown name 'torch.nn.Tanh'"),
        ('policy_kwargs: "dict(activation_fn=nn.Tanh.__subclasses__)"', "unknown name 'nn.Tanh.__subclasses__'"),
        ("policy_kwargs: \"dict(activation_fn='nn.Tanh')\"", "activation_fn must be one of the names nn.Tanh"),
        ("policy_kwargs: {activation_fn: tanh}", "activation_fn must be one of the names"),
        ('policy_kwargs: "dict(net_arch=[64, 64]"', "is not a Python expression"),
        ('policy_kwargs: "dict(log_std_init=-2.0, log_std_init=-1.0)"', r"\['log_std_init'\] given more than once"),
        ('policy_kwargs: "dict(net_arch=[n for n in range(3)])"', "is not allowed"),
        ('policy_kwargs: "dict(**kwargs)"', "is not allowed"),
        ('policy_kwargs: "dict(log_std_init=(lambda: -2.0)())"', "is not allowed"),
        ('policy_kwargs: "dict(log_std_init=-(-2.0))"', "is not allowed"),
        ('policy_kwargs: "{1: 64}"', "a dict's keys must be strings"),
        ('policy_kwargs: "dict(net_arch=dict(pi=[64]))"', r"net_arch.vf must be a list"),
        ('policy_kwargs: "dict(net_arch=[64, 0])"', r"net_arch_pi must be >= 1"),
        ('policy_kwargs: "[64, 64]"', "policy_kwargs must be a mapping"),
        ('normalize: "dict(norm_obs=True, clip_obs=5.0)"', r"normalize: unknown key 'clip_obs'"),
        ('normalize: "print(1)"', "is not allowed"),
        ('normalize: "dict(norm_obs=1)"', "normalize_obs must be true or false"),
        ("normalize: 1", "normalize must be true, false, a mapping or a string"),
        ("callback: os.system", "callback must be one of"),
        ("callback: [{lipm_push_env.experiments.training.ZeroInitActionHead: {verbose: 1}}]", "only lipm_push_env.experiments.training.ZeroInitActionHead takes a keyword argument, log_std"),
        ("callback: [{os.system: {log_std: [1.0]}}]", "only lipm_push_env.experiments.training.ZeroInitActionHead takes a keyword argument"),
        ("callback: [{a: {}, b: {}}]", "is one {name: {keyword: value}} mapping"),
        ("callback: [{lipm_push_env.experiments.training.ZeroInitActionHead: {log_std: [-1.0, .nan]}}]", "action_log_std must be a list of finite numbers"),
        ("callback: [{lipm_push_env.experiments.training.ZeroInitActionHead: {log_std: -1.0}}]", "action_log_std must be a list of finite numbers"),
        ("learning_rate: 3e-4", "learning_rate must be a number, got '3e-4'"),
        ("n_steps: 64.0", "n_steps must be an integer"),
        ("n_steps: 16\n  batch_size: 64", r"batch_size \(64\) must be <= n_steps \* n_envs \(16\)"),
        ("gamma: 1.5", "gamma must be <= 1"),
        ("env_kwargs: [1]", "env_kwargs must be a mapping"),
        ("sde_sample_freq: 8", r"sde_sample_freq \(8\) needs use_sde: true"),
        ("use_sde: true\n  sde_sample_freq: 0", "sde_sample_freq must be -1 .* or >= 1, got 0"),
        ("use_sde: true\n  sde_sample_freq: -2", "sde_sample_freq must be >= -1"),
        ("use_sde: 1", "use_sde must be true or false"),
    ],
)
def test_bad_entries_name_the_key_and_the_file(tmp_path, entry, message):
    with pytest.raises(ValueError, match=message) as error:
        load_entry(tmp_path, entry)
    assert str(tmp_path / "ppo.yaml") in str(error.value)


@pytest.mark.parametrize(
    "code",
    [
        "__import__('pathlib').Path({out!r}).touch()",
        "dict(log_std_init=__import__('pathlib').Path({out!r}).touch())",
        "dict(net_arch=[open({out!r}, 'w')])",
    ],
)
def test_a_string_that_would_run_code_is_refused_and_never_runs(tmp_path, code):
    out = tmp_path / "ran"
    with pytest.raises(ValueError, match="is not allowed"):
        load_entry(tmp_path, f"policy_kwargs: {json.dumps(code.format(out=str(out)))}")
    assert not out.exists()


@pytest.mark.parametrize("text", ["+".join(["1"] * 100_000), "-" * 100_000 + "1", ".".join(["nn"] * 100_000)])
def test_a_string_too_deep_for_pythons_parser_is_a_value_error(tmp_path, text):
    with pytest.raises(ValueError, match="nested too deeply"):
        load_entry(tmp_path, f'policy_kwargs: "{text}"')


def test_missing_file_or_env_id_and_bad_overrides_raise(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_config(tmp_path / "none.yaml", ENV_ID)
    with pytest.raises(ValueError, match=r"no entry for env id 'CartPole-v1' \(entries: LipmPush-v0, LipmPush-v1, LipmPush-v2, LipmPush-v3, Pendulum-v1\)"):
        load_config(DEFAULT_CONFIG_PATH, "CartPole-v1")
    with pytest.raises(ValueError, match="vec_env must be one of"):
        load_config(DEFAULT_CONFIG_PATH, ENV_ID, vec_env="process")
    with pytest.raises(ValueError, match="entries: none"):
        load_config(write_config(tmp_path, "- a list\n"), ENV_ID)
