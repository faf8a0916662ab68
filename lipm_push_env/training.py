"""PPO training of the residual agent (stable-baselines3), generic over a Gymnasium env id.

One run, from the command line (``lipm-push train``) or from :func:`train`, goes:
``train/ppo.yaml`` -> :func:`load_config` (a validated :class:`TrainConfig`, plus command-line
overrides) -> :func:`build_vec_env` (Dummy- or SubprocVecEnv inside ``VecNormalize``) ->
:func:`build_model` (PPO; the action head zeroed so the untrained residual is exactly the
analytic controller) -> ``learn`` with :class:`RolloutCheckpoint` -> the artefacts in ``out_dir``:

==========================  ==============================================================
``model.zip``               the final PPO model
``vecnormalize.pkl``        its observation (and reward) normalisation statistics
``run.json``                how the run was made: command, config as used, seed, timesteps,
                            wall time, machine; one ``segments`` entry per start or resume
``checkpoints/``            ``ppo_<N>_steps.zip`` with ``ppo_vecnormalize_<N>_steps.pkl``
``tb/PPO_1/``               TensorBoard logs; a resumed run continues in the same folder
==========================  ==============================================================

:func:`load_policy` reads ``model.zip`` and ``vecnormalize.pkl`` back for evaluation code that
steps a plain (non-vectorised) env.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import functools
import importlib.metadata
import json
import os
import pickle
import platform
import re
import shlex
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CheckpointCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import check_for_correct_spaces, set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

from lipm_push_env.params import Params, bounded

DEFAULT_CONFIG_PATH = Path(__file__).resolve().parent.parent / "train" / "ppo.yaml"
"""``train/ppo.yaml`` of the source checkout; an installed package has no copy (pass a path)."""

DEFAULT_ENV_ID = "LipmPush-v0"
MODEL_FILE = "model.zip"
VECNORMALIZE_FILE = "vecnormalize.pkl"
RUN_FILE = "run.json"
CHECKPOINT_DIR = "checkpoints"
CHECKPOINT_PREFIX = "ppo"
TENSORBOARD_DIR = "tb"
TENSORBOARD_RUN = "PPO"

TORCH_THREADS = 1
"""One torch thread: with small MLPs on 2 cores, more threads only add contention (measured)."""

VEC_ENVS: dict[str, type[DummyVecEnv] | type[SubprocVecEnv]] = {"dummy": DummyVecEnv, "subproc": SubprocVecEnv}
POLICIES = ("MlpPolicy", "MultiInputPolicy")
ACTIVATIONS: dict[str, type[torch.nn.Module]] = {
    "tanh": torch.nn.Tanh,
    "relu": torch.nn.ReLU,
    "elu": torch.nn.ELU,
    "leaky_relu": torch.nn.LeakyReLU,
}

QUICK_SETTINGS: dict[str, int] = {
    "n_timesteps": 384,
    "n_envs": 2,
    "n_steps": 64,
    "batch_size": 64,
    "n_epochs": 2,
    "checkpoint_freq": 128,
}
"""What ``--quick`` changes: three rollouts of 2 x 64 steps and a checkpoint after each update."""

RESUME_MAY_CHANGE = ("n_timesteps", "vec_env", "checkpoint_freq")
"""Config fields a resumed run may change; any other change would silently mix two experiments."""

# Each kind of field annotation -> (test of a value, what the error says the value must be).
_KINDS: dict[str, tuple[Callable[[Any], bool], str]] = {
    "int": (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "str": (lambda v: isinstance(v, str), "a string"),
    "tuple[int, ...]": (
        lambda v: isinstance(v, tuple) and all(isinstance(i, int) and not isinstance(i, bool) for i in v),
        "a list of integers",
    ),
    "dict[str, Any]": (lambda v: isinstance(v, dict) and all(isinstance(k, str) for k in v), "a mapping with string keys"),
}

# Choice fields -> their allowed values.
_CHOICES: dict[str, tuple[str, ...]] = {
    "vec_env": tuple(VEC_ENVS),
    "policy": POLICIES,
    "activation_fn": tuple(ACTIVATIONS),
}

# TrainConfig fields passed to PPO() under the same name.
_PPO_ARGS = (
    "learning_rate",
    "n_steps",
    "batch_size",
    "n_epochs",
    "gamma",
    "gae_lambda",
    "clip_range",
    "ent_coef",
    "vf_coef",
    "max_grad_norm",
)


@dataclasses.dataclass(frozen=True)
class TrainConfig(Params):
    """Everything a PPO run depends on except its seed. Defaults are stable-baselines3's PPO defaults."""

    env_id: str
    """Gymnasium env id, e.g. "LipmPush-v0" or "Pendulum-v1"."""
    n_envs: int = bounded(1, ge=1, doc="environments stepped in parallel")
    vec_env: str = "dummy"
    """"dummy" (all envs in this process) or "subproc" (one process each)."""
    n_timesteps: int = bounded(1_000_000, ge=1, doc="env steps to train for; PPO rounds up to whole rollouts")
    checkpoint_freq: int = bounded(100_000, ge=1, doc="env steps between checkpoints")
    zero_init_action: bool = False
    """True: zero the action head's weights and bias, so the untrained policy's mean action is exactly 0."""
    policy: str = "MlpPolicy"
    """stable-baselines3 policy name: "MlpPolicy" or "MultiInputPolicy"."""
    learning_rate: float = bounded(3e-4, gt=0, doc="Adam step size")
    n_steps: int = bounded(2048, ge=1, doc="steps per env in one rollout")
    batch_size: int = bounded(64, ge=2, doc="minibatch size of the updates")
    n_epochs: int = bounded(10, ge=1, doc="passes over each rollout")
    gamma: float = bounded(0.99, gt=0, le=1, doc="discount factor (also VecNormalize's reward discount)")
    gae_lambda: float = bounded(0.95, ge=0, le=1, doc="GAE bias-variance trade-off")
    clip_range: float = bounded(0.2, gt=0, doc="PPO's probability-ratio clip")
    ent_coef: float = bounded(0.0, ge=0, doc="entropy bonus weight")
    vf_coef: float = bounded(0.5, ge=0, doc="value-loss weight")
    max_grad_norm: float = bounded(0.5, gt=0, doc="gradient-norm clip")
    log_std_init: float = bounded(0.0, doc="initial log standard deviation of the Gaussian policy (log of action units)")
    net_arch_pi: tuple[int, ...] = bounded((64, 64), ge=1, doc="hidden layer widths of the policy network")
    net_arch_vf: tuple[int, ...] = bounded((64, 64), ge=1, doc="hidden layer widths of the value network")
    activation_fn: str = "tanh"
    """Hidden-layer activation: "tanh", "relu", "elu" or "leaky_relu"."""
    ortho_init: bool = True
    """stable-baselines3's orthogonal initialisation (action head gain 0.01)."""
    normalize_obs: bool = False
    """VecNormalize the observations (running mean and variance)."""
    normalize_reward: bool = False
    """VecNormalize the rewards (running variance of the discounted return)."""
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    """Keyword arguments of ``gymnasium.make``."""

    def __post_init__(self) -> None:
        super().__post_init__()
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.type in _KINDS and not _KINDS[f.type][0](value):
                raise ValueError(f"TrainConfig.{f.name} must be {_KINDS[f.type][1]}, got {value!r}")
            if f.name in _CHOICES and value not in _CHOICES[f.name]:
                raise ValueError(f"TrainConfig.{f.name} must be one of {_CHOICES[f.name]}, got {value!r}")
        rollout = self.n_steps * self.n_envs
        if rollout < 2:
            raise ValueError("TrainConfig.n_steps * n_envs must be > 1: PPO needs two samples to normalise advantages")
        if self.batch_size > rollout:
            raise ValueError(
                f"TrainConfig.batch_size ({self.batch_size}) must be <= n_steps * n_envs ({rollout}), the rollout size"
            )

    def quick(self) -> TrainConfig:
        """A copy small enough for tests and smoke runs (:data:`QUICK_SETTINGS`)."""
        return self.replace(**QUICK_SETTINGS)

    def policy_kwargs(self) -> dict[str, Any]:
        """The ``policy_kwargs`` of PPO's policy."""
        return {
            "log_std_init": self.log_std_init,
            "net_arch": {"pi": list(self.net_arch_pi), "vf": list(self.net_arch_vf)},
            "activation_fn": ACTIVATIONS[self.activation_fn],
            "ortho_init": self.ortho_init,
        }

    def as_json(self) -> dict[str, Any]:
        """The config as plain JSON values (tuples become lists), as stored in run.json."""
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_json(cls, fields: dict[str, Any]) -> TrainConfig:
        """The inverse of :meth:`as_json`."""
        tuples = {f.name for f in dataclasses.fields(cls) if f.type == "tuple[int, ...]"}
        return cls(**{name: tuple(value) if name in tuples else value for name, value in fields.items()})


_FLAT_KEYS = (
    "n_envs",
    "vec_env",
    "n_timesteps",
    "checkpoint_freq",
    "zero_init_action",
    "policy",
    *_PPO_ARGS,
    "env_kwargs",
)
_POLICY_KWARGS_KEYS = ("log_std_init", "net_arch", "activation_fn", "ortho_init")
_NORMALIZE_KEYS = {"obs": "normalize_obs", "reward": "normalize_reward"}


def _mapping(value: Any, where: str, known: tuple[str, ...]) -> dict[str, Any]:
    """``value`` as a mapping whose keys are all in ``known``; else a ValueError naming ``where``."""
    if not isinstance(value, dict):
        raise ValueError(f"{where} must be a mapping, got {value!r}")
    for key in value:
        if key not in known:
            raise ValueError(f"{where}: unknown key {key!r} (known keys: {', '.join(known)})")
    return value


def _net_arch(value: Any, where: str) -> dict[str, tuple[int, ...]]:
    """A YAML ``net_arch``, a list shared by both networks or ``{pi: [...], vf: [...]}``, as config fields."""
    if isinstance(value, list):
        return {"net_arch_pi": tuple(value), "net_arch_vf": tuple(value)}
    arch = _mapping(value, where, ("pi", "vf"))
    for key in ("pi", "vf"):
        if not isinstance(arch.get(key), list):
            raise ValueError(f"{where}.{key} must be a list of layer widths, got {arch.get(key)!r}")
    return {"net_arch_pi": tuple(arch["pi"]), "net_arch_vf": tuple(arch["vf"])}


def config_fields(entry: Any, where: str) -> dict[str, Any]:
    """The :class:`TrainConfig` fields of one YAML entry; unknown keys raise a ValueError naming ``where``."""
    entry = _mapping(entry, where, (*_FLAT_KEYS, "policy_kwargs", "normalize"))
    fields = {key: entry[key] for key in _FLAT_KEYS if key in entry}
    policy_kwargs = _mapping(entry.get("policy_kwargs", {}), f"{where}.policy_kwargs", _POLICY_KWARGS_KEYS)
    fields.update({key: value for key, value in policy_kwargs.items() if key != "net_arch"})
    if "net_arch" in policy_kwargs:
        fields.update(_net_arch(policy_kwargs["net_arch"], f"{where}.policy_kwargs.net_arch"))
    normalize = _mapping(entry.get("normalize", {}), f"{where}.normalize", tuple(_NORMALIZE_KEYS))
    fields.update({_NORMALIZE_KEYS[key]: value for key, value in normalize.items()})
    return fields


def load_config(path: str | os.PathLike[str], env_id: str, **overrides: Any) -> TrainConfig:
    """The config of ``env_id`` in the YAML file at ``path``, with ``overrides`` (None values ignored).

    Raises ValueError for a missing file, an env id the file lacks, an unknown key (naming the key
    and the file) or an invalid value (naming the field and the file).
    """
    path = Path(path)
    if not path.is_file():
        hint = ": the default is the source checkout's train/ppo.yaml, pass a config path" if path == DEFAULT_CONFIG_PATH else ""
        raise ValueError(f"config file {path} does not exist{hint}")
    with path.open(encoding="utf-8") as stream:
        document = yaml.safe_load(stream)
    if not isinstance(document, dict) or env_id not in document:
        known = ", ".join(map(str, document)) if isinstance(document, dict) else "none"
        raise ValueError(f"{path} has no entry for env id {env_id!r} (entries: {known})")
    where = f"{path} [{env_id}]"
    fields = config_fields(document[env_id], where)
    fields.update(_given(overrides))
    try:
        return TrainConfig(env_id=env_id, **fields)
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from error


def recorded_run(out_dir: str | os.PathLike[str], **overrides: Any) -> tuple[TrainConfig, int]:
    """The config (with ``overrides``, None values ignored) and seed that the run in ``out_dir`` last used."""
    run_path = Path(out_dir) / RUN_FILE
    if not run_path.is_file():
        raise ValueError(f"nothing to resume in {run_path.parent}: it has no {RUN_FILE}")
    record = json.loads(run_path.read_text(encoding="utf-8"))
    return TrainConfig.from_json({**record["config"], **_given(overrides)}), record["seed"]


def _given(overrides: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in overrides.items() if value is not None}


def make_env(env_id: str, **env_kwargs: Any) -> gym.Env:
    """``gymnasium.make(env_id, **env_kwargs)``.

    The vector envs get this function rather than the id, so a SubprocVecEnv worker unpickles it
    by reference and imports this package first, which registers ``LipmPush-v0`` there too.
    """
    return gym.make(env_id, **env_kwargs)


def build_vec_env(config: TrainConfig, seed: int, stats_path: Path | None = None) -> VecNormalize:
    """``config.n_envs`` monitored, seeded envs (env i gets seed + i) inside VecNormalize.

    With ``stats_path`` the VecNormalize statistics and settings are loaded from that file
    (a checkpoint's); otherwise they start fresh with the config's normalisation flags.
    """
    venv = make_vec_env(
        functools.partial(make_env, config.env_id),
        n_envs=config.n_envs,
        seed=seed,
        env_kwargs=dict(config.env_kwargs),
        vec_env_cls=VEC_ENVS[config.vec_env],
    )
    if stats_path is not None:
        return VecNormalize.load(str(stats_path), venv)
    return VecNormalize(venv, norm_obs=config.normalize_obs, norm_reward=config.normalize_reward, gamma=config.gamma)


def build_model(config: TrainConfig, env: VecNormalize, seed: int, tensorboard_log: Path | None) -> PPO:
    """A fresh PPO model on ``env`` (CPU); with ``config.zero_init_action`` its mean action is exactly 0."""
    model = PPO(
        config.policy,
        env,
        policy_kwargs=config.policy_kwargs(),
        tensorboard_log=None if tensorboard_log is None else str(tensorboard_log),
        seed=seed,
        device="cpu",
        **{name: getattr(config, name) for name in _PPO_ARGS},
    )
    if config.zero_init_action:
        # A zero action is the analytic controller: start the residual exactly there. The head
        # still learns (its gradient is latent x dL/da), unlike a zeroed hidden layer.
        with torch.no_grad():
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()
    return model


class RolloutCheckpoint(CheckpointCallback):
    """SB3's CheckpointCallback, but saving model and VecNormalize statistics only between an update
    and the next rollout, once ``save_freq`` env steps have passed since the last save.

    SB3's own callback saves mid-rollout: the weights then lag the saved timestep count by the
    partial rollout, which a resume would silently skip. Here a checkpoint's weights, statistics
    and timestep count always match. ``on_save(timesteps)`` runs after every save.
    """

    def __init__(self, save_freq: int, save_path: Path, on_save: Callable[[int], None]):
        super().__init__(save_freq=save_freq, save_path=str(save_path), name_prefix=CHECKPOINT_PREFIX, save_vecnormalize=True)
        self.on_save = on_save
        self.last_saved = 0

    def _on_training_start(self) -> None:
        self.last_saved = self.model.num_timesteps

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if self.model.num_timesteps - self.last_saved >= self.save_freq:
            self.save()

    def save(self) -> None:
        """Save the model and its VecNormalize statistics at the current timestep count."""
        self.num_timesteps = self.model.num_timesteps
        self.model.save(self._checkpoint_path(extension="zip"))
        self.model.get_vec_normalize_env().save(self._checkpoint_path("vecnormalize_", extension="pkl"))
        self.last_saved = self.num_timesteps
        self.on_save(self.num_timesteps)


@dataclasses.dataclass(frozen=True)
class Checkpoint:
    """One saved checkpoint: model and VecNormalize statistics after ``timesteps`` env steps."""

    timesteps: int
    model_path: Path
    vecnormalize_path: Path


def latest_checkpoint(checkpoint_dir: Path) -> Checkpoint | None:
    """The checkpoint with the most timesteps whose model and statistics both exist, or None."""
    pattern = re.compile(rf"{CHECKPOINT_PREFIX}_(\d+)_steps\.zip")
    found = []
    for path in checkpoint_dir.glob(f"{CHECKPOINT_PREFIX}_*_steps.zip"):
        match = pattern.fullmatch(path.name)
        if match is None:
            continue
        stats = checkpoint_dir / f"{CHECKPOINT_PREFIX}_vecnormalize_{match.group(1)}_steps.pkl"
        if stats.is_file():
            found.append(Checkpoint(int(match.group(1)), path, stats))
    return max(found, key=lambda c: c.timesteps, default=None)


@dataclasses.dataclass(frozen=True)
class TrainResult:
    """Where a finished :func:`train` call left its artefacts, and what it did."""

    out_dir: Path
    model_path: Path
    vecnormalize_path: Path
    run_path: Path
    total_timesteps: int
    wall_time_s: float
    resumed_from: Path | None


def machine_info() -> dict[str, Any]:
    """Platform, CPU and the versions that decide a run's speed and results."""

    def version(package: str) -> str:
        try:
            return importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            return "not installed"

    return {
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "python": platform.python_version(),
        **{name: version(name) for name in ("numpy", "torch", "stable-baselines3", "gymnasium", "mujoco")},
    }


def _cpu_model() -> str:
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text(encoding="utf-8")
    except OSError:
        return platform.processor() or "unknown"
    match = re.search(r"^model name\s*:\s*(.+)$", cpuinfo, re.MULTILINE)
    return match.group(1).strip() if match else platform.processor() or "unknown"


def _resume_seed(seed: int, timesteps: int) -> int:
    """A seed for the envs and torch of a resumed segment: reusing ``seed`` would replay the first episodes."""
    return int(np.random.SeedSequence([seed, timesteps]).generate_state(1)[0] % 2**31)


def _write_json(path: Path, record: dict[str, Any]) -> None:
    """Write atomically, so an interrupted run never leaves a truncated run.json."""
    partial = path.with_suffix(".json.partial")
    partial.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    partial.replace(path)


def _previous_run(run_path: Path, checkpoint_dir: Path, config: TrainConfig, seed: int) -> tuple[dict[str, Any], Checkpoint]:
    """The record and latest checkpoint of the run to resume, after checking the resume makes sense."""
    checkpoint = latest_checkpoint(checkpoint_dir)
    if not run_path.is_file() or checkpoint is None:
        raise ValueError(f"nothing to resume in {run_path.parent}: it needs {RUN_FILE} and a checkpoint in {CHECKPOINT_DIR}/")
    record = json.loads(run_path.read_text(encoding="utf-8"))
    if record["seed"] != seed:
        raise ValueError(f"the run in {run_path.parent} has seed {record['seed']}, not {seed}: resume it with its own seed")
    stored, current = record["config"], config.as_json()
    changed = [name for name in current if name not in RESUME_MAY_CHANGE and stored.get(name) != current[name]]
    if changed:
        details = ", ".join(f"{name}: {stored.get(name)!r} -> {current[name]!r}" for name in changed)
        raise ValueError(f"cannot resume the run in {run_path.parent} with a different config ({details})")
    if checkpoint.timesteps >= config.n_timesteps:
        raise ValueError(
            f"the run in {run_path.parent} already has {checkpoint.timesteps} timesteps >= n_timesteps "
            f"{config.n_timesteps}: ask for more timesteps to continue it"
        )
    return record, checkpoint


def train(
    config: TrainConfig,
    out_dir: str | os.PathLike[str],
    seed: int,
    resume: bool = False,
    quick: bool = False,
    progress: bool = True,
) -> TrainResult:
    """Train PPO on ``config.env_id`` and write the artefacts of the module docstring to ``out_dir``.

    ``resume``: continue the run in ``out_dir`` from its latest checkpoint (model, VecNormalize
    statistics, timestep count and TensorBoard curve) up to ``config.n_timesteps``; the config may
    differ only in :data:`RESUME_MAY_CHANGE`, and the envs and torch are reseeded from
    (seed, timesteps) so the continued run meets new episodes. Without ``resume``, ``out_dir``
    must not hold a run already. ``quick``: use :meth:`TrainConfig.quick`. ``progress``: SB3's
    progress bar. Sets torch to :data:`TORCH_THREADS` thread(s) for the process.
    """
    started = time.perf_counter()
    if quick:
        config = config.quick()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    out = Path(out_dir)
    run_path, checkpoint_dir, tensorboard_dir = out / RUN_FILE, out / CHECKPOINT_DIR, out / TENSORBOARD_DIR
    if resume:
        record, checkpoint = _previous_run(run_path, checkpoint_dir, config, seed)
        segment_seed = _resume_seed(seed, checkpoint.timesteps)
    else:
        if run_path.exists() or latest_checkpoint(checkpoint_dir) is not None:
            raise ValueError(f"{out} already holds a run: resume it or train into another directory")
        checkpoint, segment_seed = None, seed
        record = {
            "env_id": config.env_id,
            "seed": seed,
            "config": None,
            "total_timesteps": 0,
            "wall_time_s": 0.0,
            "finished": False,
            "segments": [],
        }
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(TORCH_THREADS)
    segment: dict[str, Any] = {
        "command": shlex.join(sys.orig_argv),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": machine_info(),
        "quick": quick,
        "seed_used": segment_seed,
        "resumed_from": None if checkpoint is None else str(checkpoint.model_path.relative_to(out)),
        "start_timesteps": 0 if checkpoint is None else checkpoint.timesteps,
        "target_timesteps": config.n_timesteps,
    }
    record.update(config=config.as_json(), finished=False)
    record["segments"].append(segment)

    def log_progress(timesteps: int) -> None:
        segment.update(end_timesteps=timesteps, wall_time_s=round(time.perf_counter() - started, 3))
        record.update(total_timesteps=timesteps, wall_time_s=round(sum(s["wall_time_s"] for s in record["segments"]), 3))
        _write_json(run_path, record)

    set_random_seed(segment_seed)
    env = build_vec_env(config, segment_seed, None if checkpoint is None else checkpoint.vecnormalize_path)
    try:
        if checkpoint is None:
            model = build_model(config, env, segment_seed, tensorboard_dir)
        else:
            model = PPO.load(checkpoint.model_path, env=env, device="cpu", tensorboard_log=str(tensorboard_dir))
            model.set_random_seed(segment_seed)
        log_progress(model.num_timesteps)
        saver = RolloutCheckpoint(config.checkpoint_freq, checkpoint_dir, log_progress)
        model.learn(
            config.n_timesteps - model.num_timesteps,
            callback=saver,
            reset_num_timesteps=checkpoint is None,
            tb_log_name=TENSORBOARD_RUN,
            progress_bar=progress,
        )
        model.save(out / MODEL_FILE)
        env.save(str(out / VECNORMALIZE_FILE))
        if model.num_timesteps > saver.last_saved:
            saver.save()
    finally:
        env.close()
    record["finished"] = True
    log_progress(model.num_timesteps)
    return TrainResult(
        out_dir=out,
        model_path=out / MODEL_FILE,
        vecnormalize_path=out / VECNORMALIZE_FILE,
        run_path=run_path,
        total_timesteps=model.num_timesteps,
        wall_time_s=record["wall_time_s"],
        resumed_from=None if checkpoint is None else checkpoint.model_path,
    )


@dataclasses.dataclass(frozen=True)
class Policy:
    """A trained model with its frozen observation statistics, for a plain (non-vectorised) env."""

    model: PPO
    normalizer: VecNormalize
    """Unattached to any env; used only for ``normalize_obs`` with the saved statistics."""

    @property
    def observation_space(self) -> gym.Space:
        return self.model.observation_space

    @property
    def action_space(self) -> gym.Space:
        return self.model.action_space

    def predict(self, obs: Any) -> np.ndarray:
        """The deterministic action for one observation, or one action per row of a batch.

        The observation is cast to the observation space's dtype and normalised exactly as the
        training VecNormalize did; the action is clipped to the action space like SB3's predict.
        """
        obs = np.asarray(obs, dtype=self.observation_space.dtype)
        action, _ = self.model.predict(self.normalizer.normalize_obs(obs), deterministic=True)
        return action


def load_policy(model_dir: str | os.PathLike[str], env: gym.Env | None = None) -> Policy:
    """The policy in ``model_dir`` (``model.zip`` with ``vecnormalize.pkl``), statistics frozen.

    With ``env``, its observation and action spaces must match the model's (ValueError otherwise).
    """
    model_dir = Path(model_dir)
    for name in (MODEL_FILE, VECNORMALIZE_FILE):
        if not (model_dir / name).is_file():
            raise ValueError(f"{model_dir} has no {name}: not a training output directory")
    model = PPO.load(model_dir / MODEL_FILE, device="cpu")
    with (model_dir / VECNORMALIZE_FILE).open("rb") as stream:
        normalizer = pickle.load(stream)
    normalizer.training = False
    normalizer.norm_reward = False
    if env is not None:
        check_for_correct_spaces(env, model.observation_space, model.action_space)
    return Policy(model=model, normalizer=normalizer)


def throughput_fps(config: TrainConfig, rollouts: int = 2, seed: int = 0) -> float:
    """Env steps per wall second of PPO training (collection and updates) over ``rollouts`` rollouts.

    One rollout and update run first, untimed, so process start-up and first-call costs are excluded.
    """
    torch.set_num_threads(TORCH_THREADS)
    env = build_vec_env(config, seed)
    try:
        model = build_model(config, env, seed, tensorboard_log=None)
        rollout = config.n_steps * config.n_envs
        model.learn(rollout)
        started = time.perf_counter()
        model.learn(rollouts * rollout, reset_num_timesteps=False)
        return rollouts * rollout / (time.perf_counter() - started)
    finally:
        env.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``lipm-push train`` and ``train/train.py``."""
    parser.add_argument("--env-id", help=f"Gymnasium env id, an entry of the config (default {DEFAULT_ENV_ID})")
    parser.add_argument("--config", type=Path, default=DEFAULT_CONFIG_PATH, help="hyperparameter YAML (default: the checkout's train/ppo.yaml)")
    parser.add_argument("--out", type=Path, required=True, help="output directory of the run, e.g. runs/NAME")
    parser.add_argument("--seed", type=int, help="seed of torch, numpy and the envs (default 0; with --resume: the run's)")
    parser.add_argument("--timesteps", type=int, help="override n_timesteps (with --resume: the new total)")
    parser.add_argument("--n-envs", type=int, help="override n_envs")
    parser.add_argument("--vec-env", choices=tuple(VEC_ENVS), help="override vec_env")
    parser.add_argument(
        "--resume", action="store_true", help="continue the run in --out from its latest checkpoint, with the config it recorded"
    )
    parser.add_argument("--quick", action="store_true", help=f"a tiny run for tests: {QUICK_SETTINGS} (no --timesteps)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Train as the arguments say; print where the artefacts are. Bad input: message and exit code 2."""
    overrides = {"n_timesteps": args.timesteps, "n_envs": args.n_envs, "vec_env": args.vec_env}
    try:
        if args.resume:
            if args.quick:
                raise ValueError("--resume continues with the config the run recorded: drop --quick")
            config, seed = recorded_run(args.out, **overrides)
            seed = seed if args.seed is None else args.seed
            if args.env_id not in (None, config.env_id):
                raise ValueError(f"the run in {args.out} trains {config.env_id}, not {args.env_id}")
        else:
            if args.quick and args.timesteps is not None:
                raise ValueError("--quick sets its own timesteps: drop --timesteps")
            config = load_config(args.config, args.env_id or DEFAULT_ENV_ID, **overrides)
            seed = 0 if args.seed is None else args.seed
        result = train(config, args.out, seed, resume=args.resume, quick=args.quick, progress=not args.no_progress)
    except ValueError as error:
        print(f"train: {error}", file=sys.stderr)
        return 2
    print(f"{result.total_timesteps} timesteps in {result.wall_time_s:.1f} s; model, statistics and run record in {result.out_dir}")
    return 0
