"""The training's second algorithm and its memory: SAC from ``hyperparams/sac.yaml`` (config, zero
start, checkpoints with the latest replay buffer, resume, the command line, evaluation) and
``frame_stack`` (VecFrameStack in training, the same stack in :meth:`Policy.actor`, recorded by
run.json and rl-zoo3's config.yml), and the study's ``memory`` and ``sac`` methods."""

from __future__ import annotations

import json
import shutil
from collections import OrderedDict
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.save_util import load_from_pkl
from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecNormalize

from lipm_push_env import cli
from lipm_push_env.envs.scenarios import Scenario
from lipm_push_env.experiments import episodes, study, training
from lipm_push_env.experiments.episodes import run_episode
from lipm_push_env.experiments.models import find_model
from lipm_push_env.experiments.train_config import (
    DEFAULT_CONFIG_PATH,
    DEFAULT_CONFIG_PATHS,
    QUICK_SAC_SETTINGS,
    SAC_DEFAULTS,
    ZERO_INIT_ACTION_HEAD,
    TrainConfig,
    load_config,
)

ENV_ID = "LipmPush-v3"
FRAMES = 3
OBS = 33  # LipmPush-v3's observation size
SAC_PATH = DEFAULT_CONFIG_PATHS["sac"]
SAC_CONFIG = load_config(SAC_PATH, ENV_ID, "sac")
SAC_QUICK = SAC_CONFIG.quick()
SAC_LOG_STD = (-2.3, -4.6, -0.7, -2.3)  # sac.yaml's LipmPush-v3 ZeroInitActionHead log_std
SAC_ROWS = QUICK_SAC_SETTINGS["n_timesteps"] // QUICK_SAC_SETTINGS["n_envs"]  # replay rows after a quick run


@pytest.fixture(scope="module")
def stacked_run(tmp_path_factory) -> training.TrainResult:
    config = load_config(DEFAULT_CONFIG_PATH, ENV_ID, frame_stack=FRAMES)
    return training.train(config, tmp_path_factory.mktemp("stacked") / "run", 0, quick=True, progress=False)


@pytest.fixture(scope="module")
def sac_run(tmp_path_factory) -> training.TrainResult:
    return training.train(SAC_CONFIG, tmp_path_factory.mktemp("sac") / "run", 0, quick=True, progress=False)


@pytest.fixture(scope="module")
def sac_resumed(sac_run, tmp_path_factory) -> training.TrainResult:
    """The quick SAC run (copied, so its own 384-step buffer stays) resumed to 512 steps."""
    out = tmp_path_factory.mktemp("sac-resumed") / "run"
    shutil.copytree(sac_run.out_dir, out)
    return training.train(SAC_QUICK.replace(n_timesteps=512), out, 0, resume=True, progress=False)


@pytest.fixture
def fresh_episode_envs(monkeypatch):
    """run_episode on envs it has not played before, as the reference loops' fresh ``gymnasium.make``:
    a LipmPush-v3 env's episode still depends on the last residual of the episode before it where the
    new episode's gait starts its first walk (env.reset builds that start before resetting the residual)."""
    monkeypatch.setattr(episodes, "_envs", {})


def write_yaml(path: Path, document: dict) -> Path:
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    return path


# --- frame_stack -----------------------------------------------------------------------------------


def test_build_vec_env_stacks_the_normalised_observations_only_when_asked():
    config = load_config(DEFAULT_CONFIG_PATH, ENV_ID).quick()
    stacked = training.build_vec_env(config.replace(frame_stack=FRAMES), seed=0)
    plain = training.build_vec_env(config, seed=0)
    try:
        assert isinstance(stacked, VecFrameStack) and isinstance(stacked.venv, VecNormalize)
        assert stacked.observation_space.shape == (FRAMES * OBS,)
        assert isinstance(plain, VecNormalize) and plain.observation_space.shape == (OBS,)
        obs = stacked.reset()
        # Zeros before the episode's first observation, the newest last.
        np.testing.assert_array_equal(obs[:, : (FRAMES - 1) * OBS], 0.0)
        assert np.abs(obs[:, -OBS:]).max() > 0
    finally:
        stacked.close()
        plain.close()


def test_a_stacked_run_records_frame_stack_and_its_model_sees_the_stack(stacked_run):
    record = json.loads(stacked_run.run_path.read_text())
    assert record["config"]["frame_stack"] == FRAMES and record["config"]["algo"] == "ppo"
    assert PPO.load(stacked_run.model_path, device="cpu").observation_space.shape == (FRAMES * OBS,)
    assert find_model(stacked_run.out_dir).frame_stack == FRAMES
    # A checkpoint's record is its run's run.json, one folder up.
    checkpoint = stacked_run.out_dir / "checkpoints" / "ppo_256_steps.zip"
    assert (find_model(checkpoint).frame_stack, find_model(checkpoint).algo) == (FRAMES, "ppo")
    # A bare copy of the model records nothing: 1.
    bare = stacked_run.out_dir.parent / "bare"
    bare.mkdir(exist_ok=True)
    shutil.copy(stacked_run.model_path, bare / "model.zip")
    assert find_model(bare).frame_stack == 1


def sb3_stacked_episode(run: training.TrainResult, seed: int, steps: int) -> tuple[list[np.ndarray], list[bool]]:
    """The deterministic actions of stable-baselines3's own stack: DummyVecEnv -> VecNormalize (frozen) -> VecFrameStack."""
    model = PPO.load(run.model_path, device="cpu")
    venv = VecNormalize.load(str(run.vecnormalize_path), DummyVecEnv([lambda: gym.make(ENV_ID)]))
    venv.training, venv.norm_reward = False, False
    venv = VecFrameStack(venv, FRAMES)
    venv.seed(seed)
    obs = venv.reset()
    actions, dones = [], []
    for _ in range(steps):
        action, _ = model.predict(obs, deterministic=True)
        obs, _, done, _ = venv.step(action)
        actions.append(action[0])
        dones.append(bool(done[0]))
    venv.close()
    return actions, dones


def test_policy_actor_acts_exactly_as_the_vec_frame_stack_it_was_trained_in(stacked_run):
    seed, steps = 5, 60
    expected, dones = sb3_stacked_episode(stacked_run, seed, steps)
    assert any(dones[:-1]), "the window should cross an episode's end, where both stacks restart from zeros"
    env = gym.make(ENV_ID)
    policy = training.load_policy(stacked_run.out_dir, env=env)
    assert policy.frame_stack == FRAMES
    obs, _ = env.reset(seed=seed)
    act = policy.actor()
    history_free = []
    for step in range(steps):
        action = act(obs)
        np.testing.assert_array_equal(action, expected[step], err_msg=f"step {step}")
        # The same model on the current observation repeated: what the stack changes.
        tiled = np.tile(policy.normalizer.normalize_obs(obs.astype(np.float32)), FRAMES)
        history_free.append(policy.model.predict(tiled, deterministic=True)[0])
        obs, _, terminated, truncated, _ = env.step(action)
        assert (terminated or truncated) == dones[step]
        if terminated or truncated:
            obs, _ = env.reset()
            act = policy.actor()
    assert np.abs(np.array(expected)).max() > 0  # the trained head is no longer zero
    assert not np.array_equal(np.array(history_free), np.array(expected))  # so the equality above says something


def test_a_stacked_model_refuses_predict_and_an_unstacked_expectation(stacked_run):
    env = gym.make(ENV_ID)
    policy = training.load_policy(stacked_run.out_dir)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"Policy\.actor\(\)"):
        policy.predict(obs)
    with pytest.raises(ValueError, match=f"^the model expects {FRAMES * OBS} observations, {ENV_ID} gives {OBS}$"):
        training.check_spaces(policy.model, env)
    training.check_spaces(policy.model, env, FRAMES)
    with pytest.raises(ValueError, match=f"expects {FRAMES * OBS} observations, {ENV_ID} gives {4 * OBS} \\(4 stacked\\)"):
        training.check_spaces(policy.model, env, 4)


def test_run_episode_plays_a_stacked_model_with_its_history(stacked_run, fresh_episode_envs):
    scenario, seed = Scenario("sliding", obstacle_mass_kg=3.0, friction=0.2), 11
    result = run_episode("residual", scenario, seed, False, model_dir=stacked_run.out_dir, env_id=ENV_ID)
    env = gym.make(ENV_ID)
    act = training.load_policy(stacked_run.out_dir, env=env).actor()
    obs, _ = env.reset(seed=seed, options=scenario.as_options())
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(act(obs))
        total += float(reward)
        steps += 1
        done = terminated or truncated
    assert result.policy == "residual" and (result.episode_steps, result.episode_return) == (steps, pytest.approx(total, abs=1e-9))


def zoo_run(log: Path, source: training.TrainResult, config_extra: dict) -> Path:
    """A folder laid out as rl-zoo3 leaves a run (see tests/test_eval_models.py), with ``source``'s model and statistics."""
    run_dir = log / "ppo" / f"{ENV_ID}_1"
    params = run_dir / ENV_ID
    params.mkdir(parents=True)
    shutil.copy(source.model_path, run_dir / f"{ENV_ID}.zip")
    shutil.copy(source.vecnormalize_path, params / "vecnormalize.pkl")
    args = OrderedDict([("algo", "ppo"), ("env", ENV_ID), ("env_kwargs", None), ("seed", 0), ("n_timesteps", 384)])
    config = OrderedDict([("env_kwargs", {}), ("n_envs", 2), ("normalize", True), ("policy", "MlpPolicy"), *config_extra.items()])
    (params / "args.yml").write_text(yaml.dump(args), encoding="utf-8")
    (params / "config.yml").write_text(yaml.dump(config), encoding="utf-8")
    return run_dir


def test_an_rl_zoo3_run_stacks_as_its_config_yml_says(stacked_run, tmp_path):
    stacked = zoo_run(tmp_path / "stacked", stacked_run, {"frame_stack": FRAMES})
    source = find_model(stacked)
    assert (source.frame_stack, source.algo, source.env_id) == (FRAMES, "ppo", ENV_ID)
    env = gym.make(ENV_ID)
    assert training.load_policy(stacked, env=env).frame_stack == FRAMES
    unstacked = zoo_run(tmp_path / "plain", stacked_run, {})
    assert find_model(unstacked).frame_stack == 1
    with pytest.raises(ValueError, match=f"expects {FRAMES * OBS} observations"):
        training.load_policy(unstacked, env=env)


# --- TrainConfig and load_config --------------------------------------------------------------------


def test_a_sac_entry_starts_from_sacs_defaults_not_ppos(tmp_path):
    path = write_yaml(tmp_path / "h.yaml", {"Pendulum-v1": {"n_timesteps": 1000}})
    sac = load_config(path, "Pendulum-v1", "sac")
    assert (sac.algo, sac.batch_size, sac.ent_coef, sac.log_std_init) == ("sac", 256, "auto", -3.0)
    assert (sac.net_arch_pi, sac.net_arch_vf) == ((256, 256), (256, 256))
    assert {key: getattr(sac, key) for key in SAC_DEFAULTS} == SAC_DEFAULTS
    ppo = load_config(path, "Pendulum-v1")
    assert (ppo.algo, ppo.batch_size, ppo.ent_coef, ppo.log_std_init) == ("ppo", 64, 0.0, 0.0)
    # The entry's own values win over the defaults.
    given = write_yaml(tmp_path / "g.yaml", {"Pendulum-v1": {"batch_size": 32, "ent_coef": 0.05, "frame_stack": 2}})
    assert (lambda c: (c.batch_size, c.ent_coef, c.frame_stack))(load_config(given, "Pendulum-v1", "sac")) == (32, 0.05, 2)


def test_ent_coef_auto_is_sacs_only():
    with pytest.raises(ValueError, match="ent_coef must be a number >= 0 for ppo, got 'auto'"):
        TrainConfig(env_id="Pendulum-v1", ent_coef="auto")
    with pytest.raises(ValueError, match=r"\[Pendulum-v1\]: TrainConfig.ent_coef must be a number >= 0 for ppo"):
        load_config(DEFAULT_CONFIG_PATH, "Pendulum-v1", ent_coef="auto_0.1")
    for good in ("auto", "auto_0.1", "auto_1e-2", 0.0, 0.2):
        assert TrainConfig(env_id="Pendulum-v1", algo="sac", ent_coef=good).ent_coef == good


@pytest.mark.parametrize("bad", ["auto_-1", "auto_x", "auto_0", "auto_.", "autox", "Auto", "auto_inf"])
def test_sac_rejects_ent_coef_strings_that_are_not_auto_with_a_positive_start(bad):
    with pytest.raises(ValueError, match='must be a number >= 0, or "auto" or "auto_<initial value > 0>" for sac'):
        TrainConfig(env_id="Pendulum-v1", algo="sac", ent_coef=bad)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"gradient_steps": 0}, "gradient_steps must be >= 1 or -1"),
        ({"gradient_steps": -2}, "gradient_steps"),
        ({"ent_coef": -0.1}, "ent_coef must be a number >= 0"),
        ({"ent_coef": True}, "ent_coef must be a number >= 0"),
        ({"frame_stack": 0}, "frame_stack"),
        ({"tau": 0.0}, "tau"),
        ({"algo": "td3"}, r"TrainConfig.algo must be one of \('ppo', 'sac'\)"),
    ],
)
def test_bad_sac_and_stacking_settings_raise_naming_them(changes, message):
    with pytest.raises(ValueError, match=message):
        TrainConfig(env_id="Pendulum-v1", algo=changes.pop("algo", "sac"), **changes)


def test_gradient_steps_minus_one_is_allowed():
    assert TrainConfig(env_id="Pendulum-v1", algo="sac", gradient_steps=-1).gradient_steps == -1


def test_a_key_of_the_other_algorithm_is_named_as_its_setting(tmp_path):
    sac_file = write_yaml(tmp_path / "sac.yaml", {"Pendulum-v1": {"n_timesteps": 100, "n_steps": 64}})
    with pytest.raises(ValueError, match=r"sac\.yaml \[Pendulum-v1\]: unknown key 'n_steps' \(a setting of PPO, not of SAC\)"):
        load_config(sac_file, "Pendulum-v1", "sac")
    ppo_file = write_yaml(tmp_path / "ppo.yaml", {"Pendulum-v1": {"buffer_size": 1000}})
    with pytest.raises(ValueError, match=r"unknown key 'buffer_size' \(a setting of SAC, not of PPO\)"):
        load_config(ppo_file, "Pendulum-v1")
    # The critic of SAC's policy_kwargs is qf, and SAC has no ortho_init.
    for kwargs, message in (("dict(net_arch=dict(pi=[8], vf=[8]))", "unknown key 'vf'"), ("dict(ortho_init=True)", "unknown key 'ortho_init'")):
        path = write_yaml(tmp_path / "k.yaml", {"Pendulum-v1": {"policy_kwargs": kwargs}})
        with pytest.raises(ValueError, match=message):
            load_config(path, "Pendulum-v1", "sac")
        load_config(path, "Pendulum-v1")  # PPO takes them


def test_an_unknown_algorithm_is_an_error():
    with pytest.raises(ValueError, match="algo must be one of ppo, sac, got 'td3'"):
        load_config(DEFAULT_CONFIG_PATH, "Pendulum-v1", "td3")


def test_the_shipped_sac_file_loads_its_entries():
    v3 = SAC_CONFIG
    assert (v3.algo, v3.n_envs, v3.n_timesteps, v3.buffer_size, v3.learning_starts, v3.batch_size) == ("sac", 2, 200_000, 200_000, 256, 256)
    assert (v3.tau, v3.gamma, v3.train_freq, v3.gradient_steps, v3.ent_coef) == (0.005, 0.99, 1, 1, "auto_0.1")
    assert (v3.net_arch_pi, v3.net_arch_vf, v3.activation_fn) == ((64, 64), (64, 64), "nn.Tanh")
    assert v3.callback == (ZERO_INIT_ACTION_HEAD,) and v3.action_log_std == SAC_LOG_STD
    assert v3.normalize_obs and v3.normalize_reward and v3.frame_stack == 1
    pendulum = load_config(SAC_PATH, "Pendulum-v1", "sac")
    assert (pendulum.n_envs, pendulum.ent_coef, pendulum.learning_rate, pendulum.net_arch_pi) == (1, "auto", 1e-3, (64, 64))
    assert not pendulum.normalize_obs and pendulum.callback == (ZERO_INIT_ACTION_HEAD,)
    assert TrainConfig.from_json(v3.as_json()) == v3


def test_sacs_policy_and_algorithm_kwargs():
    kwargs = SAC_CONFIG.policy_kwargs()
    assert kwargs == {"log_std_init": -3.0, "net_arch": {"pi": [64, 64], "qf": [64, 64]}, "activation_fn": torch.nn.Tanh}
    assert "ortho_init" not in kwargs
    ppo = load_config(DEFAULT_CONFIG_PATH, ENV_ID).policy_kwargs()
    assert set(ppo["net_arch"]) == {"pi", "vf"} and "ortho_init" in ppo
    algo = SAC_CONFIG.algo_kwargs()
    assert algo["buffer_size"] == 200_000 and algo["ent_coef"] == "auto_0.1"
    assert not {"n_steps", "n_epochs", "clip_range", "gae_lambda", "vf_coef"} & set(algo)
    assert SAC_QUICK.n_steps == SAC_CONFIG.n_steps  # quick changes SAC's settings, not PPO's
    assert {key: getattr(SAC_QUICK, key) for key in QUICK_SAC_SETTINGS} == QUICK_SAC_SETTINGS


# --- SAC training ----------------------------------------------------------------------------------


def test_a_quick_sac_run_checkpoints_with_only_the_latest_replay_buffer(sac_run):
    names = sorted(p.name for p in (sac_run.out_dir / "checkpoints").iterdir())
    steps = (128, 256, 384)
    assert names == sorted(
        [f"sac_{n}_steps.zip" for n in steps] + [f"sac_vecnormalize_{n}_steps.pkl" for n in steps] + ["sac_replay_buffer_384_steps.pkl"]
    )
    assert [c.timesteps for c in training.checkpoints(sac_run.out_dir / "checkpoints")] == list(steps)
    assert SAC.load(sac_run.model_path, device="cpu").num_timesteps == 384
    buffer = load_from_pkl(sac_run.out_dir / "checkpoints" / "sac_replay_buffer_384_steps.pkl")
    assert buffer.size() == SAC_ROWS and buffer.n_envs == 2
    source = find_model(sac_run.out_dir)
    assert (source.algo, source.env_id, source.frame_stack) == ("sac", ENV_ID, 1)
    assert list((sac_run.out_dir / "tb" / "SAC_1").glob("events.out.tfevents.*"))
    assert json.loads(sac_run.run_path.read_text())["config"] == SAC_QUICK.as_json()


def fresh_sac(config: TrainConfig) -> tuple[SAC, np.ndarray]:
    env = training.build_vec_env(config, seed=0)
    obs = env.reset()
    model = training.build_model(config, env, seed=0, tensorboard_log=None)
    env.close()
    rng = np.random.default_rng(0)
    return model, np.concatenate([obs, rng.normal(scale=3.0, size=(100, OBS)).astype(np.float32)])


def test_a_fresh_sac_model_acts_exactly_zero_with_sac_yamls_stds():
    model, obs = fresh_sac(SAC_QUICK)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], 0.0)
    actor = model.policy.actor
    np.testing.assert_array_equal(actor.mu.weight.detach().numpy(), 0.0)
    np.testing.assert_array_equal(actor.log_std.weight.detach().numpy(), 0.0)
    np.testing.assert_array_equal(actor.log_std.bias.detach().numpy(), np.array(SAC_LOG_STD, dtype=np.float32))
    assert float(model.log_ent_coef.detach().exp()) == pytest.approx(0.1)
    # Without the callback SAC's initialisation acts otherwise.
    unzeroed, _ = fresh_sac(SAC_QUICK.replace(callback=(), action_log_std=()))
    assert np.abs(unzeroed.predict(obs, deterministic=True)[0]).max() > 0
    assert not np.allclose(unzeroed.policy.actor.log_std.bias.detach().numpy(), SAC_LOG_STD)


def test_a_sac_resume_restores_the_replay_buffer(sac_run, sac_resumed):
    out = sac_resumed.out_dir
    assert sac_resumed.total_timesteps == 512
    assert sac_resumed.resumed_from == out / "checkpoints" / "sac_384_steps.zip"
    first, second = json.loads(sac_resumed.run_path.read_text())["segments"]
    assert second["replay_buffer_restored"] is True and second["start_timesteps"] == 384
    assert sorted(p.name for p in (out / "checkpoints").glob("sac_replay_buffer_*")) == ["sac_replay_buffer_512_steps.pkl"]
    assert [c.timesteps for c in training.checkpoints(out / "checkpoints")] == [128, 256, 384, 512]
    before = load_from_pkl(sac_run.out_dir / "checkpoints" / "sac_replay_buffer_384_steps.pkl")
    after = load_from_pkl(out / "checkpoints" / "sac_replay_buffer_512_steps.pkl")
    assert after.size() == 512 // 2
    for name in ("observations", "actions", "rewards", "dones"):
        np.testing.assert_array_equal(getattr(after, name)[:SAC_ROWS], getattr(before, name)[:SAC_ROWS])
    assert SAC.load(sac_resumed.model_path, device="cpu").num_timesteps == 512


def test_a_sac_resume_without_its_buffer_says_so_and_starts_an_empty_one(sac_run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(sac_run.out_dir, out)
    (out / "checkpoints" / "sac_replay_buffer_384_steps.pkl").unlink()
    result = training.train(SAC_QUICK.replace(n_timesteps=512), out, 0, resume=True, progress=False)
    assert json.loads(result.run_path.read_text())["segments"][1]["replay_buffer_restored"] is False
    assert load_from_pkl(out / "checkpoints" / "sac_replay_buffer_512_steps.pkl").size() == 128 // 2


def test_run_episode_plays_a_sac_model(sac_run, fresh_episode_envs):
    scenario, seed = Scenario("wall", contact_phase=0.3), 7
    result = run_episode("residual", scenario, seed, False, model_dir=sac_run.out_dir, env_id=ENV_ID)
    env = gym.make(ENV_ID)
    policy = training.load_policy(sac_run.out_dir, env=env)
    assert isinstance(policy.model, SAC) and policy.actor() == policy.predict
    obs, _ = env.reset(seed=seed, options=scenario.as_options())
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(policy.predict(obs))
        total += float(reward)
        steps += 1
        done = terminated or truncated
    assert steps > 0 and (result.episode_steps, result.episode_return) == (steps, pytest.approx(total, abs=1e-9))


# --- the command line ------------------------------------------------------------------------------


def test_the_command_line_trains_sac_and_refuses_to_resume_it_as_ppo(tmp_path, capsys):
    out = tmp_path / "cli-sac"
    args = ["train", "--algo", "sac", "--quick", "--out", str(out), "--env-id", ENV_ID, "--no-progress"]
    assert cli.main(args) == 0
    capsys.readouterr()
    assert SAC.load(out / "model.zip", device="cpu").num_timesteps == QUICK_SAC_SETTINGS["n_timesteps"]
    assert json.loads((out / "run.json").read_text())["config"] == SAC_QUICK.as_json()
    assert (out / "checkpoints" / "sac_replay_buffer_384_steps.pkl").is_file()
    assert cli.main(["train", "--out", str(out), "--resume", "--algo", "ppo", "--timesteps", "512", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lipm-push train: error:") and "trains with sac, not ppo" in err


# --- the study's methods ---------------------------------------------------------------------------


def test_the_studys_memory_and_sac_methods_train_from_their_files(tmp_path):
    config = study.StudyConfig(env_id=ENV_ID, methods=("memory", "sac"))
    memory = study._train_config(config, study.RunSpec("memory", 0, 0))
    assert (memory.algo, memory.frame_stack) == ("ppo", study.MEMORY_FRAMES)
    assert memory == load_config(
        DEFAULT_CONFIG_PATH, ENV_ID, frame_stack=study.MEMORY_FRAMES, n_timesteps=config.timesteps, checkpoint_freq=config.checkpoint_freq
    )
    sac = study._train_config(config, study.RunSpec("sac", 0, 0))
    assert (sac.algo, sac.frame_stack, sac.buffer_size, sac.ent_coef) == ("sac", 1, SAC_CONFIG.buffer_size, SAC_CONFIG.ent_coef)
    assert (sac.n_timesteps, sac.checkpoint_freq) == (config.timesteps, config.checkpoint_freq)
    # A study's own (PPO) file trains its PPO methods only; SAC's comes from the package.
    own = write_yaml(tmp_path / "own.yaml", {ENV_ID: {"n_envs": 3, "n_steps": 32}})
    custom = study.StudyConfig(env_id=ENV_ID, methods=("memory", "sac"), config_file=str(own))
    assert study._train_config(custom, study.RunSpec("memory", 0, 0)).n_envs == 3
    assert study._train_config(custom, study.RunSpec("sac", 0, 0)).n_envs == SAC_CONFIG.n_envs


def test_study_checkpoints_lists_a_sac_runs_checkpoints(sac_run):
    found = study.checkpoints(sac_run.out_dir)
    folder = sac_run.out_dir / "checkpoints"
    assert found == [(n, folder / f"sac_{n}_steps.zip", folder / f"sac_vecnormalize_{n}_steps.pkl") for n in (128, 256, 384)]


def test_a_memory_checkpoints_curve_policy_is_played_stacked(stacked_run, tmp_path):
    # run_one evaluates each checkpoint through a folder of links: its run.json says the model stacks.
    (steps, model, stats), *_ = study.checkpoints(stacked_run.out_dir)
    where = study._policy_dir(tmp_path / "policy", model, stats, stacked_run.run_path)
    assert find_model(where).frame_stack == FRAMES
    result = run_episode("residual", Scenario("wall"), 900_000, False, env_id=ENV_ID, model_dirs={"residual": str(where)})
    assert result.episode_steps > 0
