"""Training of the residual agent (stable-baselines3 PPO or SAC), generic over a Gymnasium env id.

One run, from the command line (``lipm-push train``) or from :func:`train`, goes:
``lipm_push_env/hyperparams/<algo>.yaml`` -> :func:`~lipm_push_env.experiments.train_config.load_config` (a
validated :class:`~lipm_push_env.experiments.train_config.TrainConfig`, plus command-line overrides) ->
:func:`build_vec_env` (Dummy- or SubprocVecEnv inside ``VecNormalize``, and VecFrameStack where the
config stacks observations) -> :func:`build_model` (PPO or SAC, as its training starts: with the
file's ``callback`` :class:`ZeroInitActionHead` the untrained residual is exactly the analytic
controller) -> ``learn`` with the config's callbacks (:func:`config_callbacks`, as rl-zoo3 runs
them) and :class:`RolloutCheckpoint` -> the artefacts in ``out_dir``:

==========================  ==============================================================
``model.zip``               the final model
``vecnormalize.pkl``        its observation (and reward) normalisation statistics
``run.json``                how the run was made: command, config as used, seed, timesteps,
                            wall time, machine; one ``segments`` entry per start or resume
``checkpoints/``            ``<algo>_<N>_steps.zip`` with ``<algo>_vecnormalize_<N>_steps.pkl``;
                            SAC's replay buffer of the latest, ``sac_replay_buffer_<N>_steps.pkl``
``tb/<ALGO>_1/``            TensorBoard logs; a resumed run continues in the same folder
==========================  ==============================================================

:func:`load_policy` reads ``model.zip`` and ``vecnormalize.pkl`` back (or any stable-baselines3 model
:func:`~lipm_push_env.experiments.models.find_model` reads) for evaluation code that steps a plain
(non-vectorised) env.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import functools
import importlib.metadata
import json
import math
import os
import pickle
import platform
import re
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
)
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecEnv, VecFrameStack, VecNormalize
from stable_baselines3.common.vec_env.stacked_observations import StackedObservations

from lipm_push_env.envs.registration import NEWEST_ENV_ID
from lipm_push_env.experiments.benchmark import cpu_model
from lipm_push_env.experiments.models import CHECKPOINT_DIR, MODEL_FILE, RUN_FILE, VECNORMALIZE_FILES, ModelSource, algorithm_class, find_model
from lipm_push_env.experiments.train_config import (
    ALGOS,
    DEFAULT_CONFIG_PATHS,
    QUICK_SAC_SETTINGS,
    QUICK_SETTINGS,
    VEC_ENVS,
    ZERO_INIT_ACTION_HEAD,
    TrainConfig,
    given,
    load_config,
)

DEFAULT_ENV_ID = NEWEST_ENV_ID
VECNORMALIZE_FILE = VECNORMALIZE_FILES[0]
CHECKPOINT_PREFIX = "ppo"
"""The checkpoints' prefix of a PPO run; a run's is its algorithm's name (:func:`checkpoint_prefix`)."""
TENSORBOARD_DIR = "tb"
REPLAY_BUFFER = "replay_buffer"


def checkpoint_prefix(algo: str) -> str:
    """The name a run of ``algo`` gives its checkpoints: ``<prefix>_<N>_steps.zip``."""
    return algo


def replay_buffer_path(checkpoint_dir: Path | str, prefix: str, timesteps: int | str) -> Path:
    """Where an off-policy run keeps the replay buffer of its checkpoint at ``timesteps`` (SB3's
    CheckpointCallback name: ``<prefix>_replay_buffer_<N>_steps.pkl``)."""
    return Path(checkpoint_dir) / f"{prefix}_{REPLAY_BUFFER}_{timesteps}_steps.pkl"

TORCH_THREADS = 1
"""One torch thread: with small MLPs on 2 cores, more threads only add contention (measured)."""

RESUME_MAY_CHANGE = ("n_timesteps", "vec_env", "checkpoint_freq")
"""Config fields a resumed run may change; any other change would silently mix two experiments."""


def recorded_run(out_dir: str | os.PathLike[str], **overrides: Any) -> tuple[TrainConfig, int]:
    """The config (with ``overrides``, None values ignored) and seed that the run in ``out_dir`` last used."""
    run_path = Path(out_dir) / RUN_FILE
    if not run_path.is_file():
        raise ValueError(f"nothing to resume in {run_path.parent}: it has no {RUN_FILE}")
    record = json.loads(run_path.read_text(encoding="utf-8"))
    return TrainConfig.from_json({**record["config"], **given(overrides)}), record["seed"]


def make_env(env_id: str, **env_kwargs: Any) -> gym.Env:
    """``gymnasium.make(env_id, **env_kwargs)``.

    The vector envs get this function rather than the id, so a SubprocVecEnv worker unpickles it
    by reference and imports this package first, which registers ``LipmPush-v0`` there too.
    """
    return gym.make(env_id, **env_kwargs)


def wrapper_name(wrapper: Callable[[gym.Env], gym.Env] | None) -> str | None:
    """How ``run.json`` records an env wrapper (``env_wrapper``): its qualified name; None for none."""
    return None if wrapper is None else f"{wrapper.__module__}.{wrapper.__qualname__}"


def build_vec_env(
    config: TrainConfig, seed: int, stats_path: Path | None = None, wrapper: Callable[[gym.Env], gym.Env] | None = None
) -> VecEnv:
    """``config.n_envs`` monitored, seeded envs (env i gets seed + i) inside VecNormalize, and with
    ``config.frame_stack`` > 1 that inside VecFrameStack (rl-zoo3's order: the observations are
    normalised one by one, then stacked). ``wrapper``: applied to each env inside its Monitor
    (make_vec_env's ``wrapper_class``), e.g. an observation wrapper.

    With ``stats_path`` the VecNormalize statistics and settings are loaded from that file
    (a checkpoint's); otherwise they start fresh with the config's normalisation flags.
    """
    venv = make_vec_env(
        functools.partial(make_env, config.env_id),
        n_envs=config.n_envs,
        seed=seed,
        env_kwargs=dict(config.env_kwargs),
        vec_env_cls=VEC_ENVS[config.vec_env],
        wrapper_class=wrapper,
    )
    if stats_path is not None:
        normalized = VecNormalize.load(str(stats_path), venv)
    else:
        normalized = VecNormalize(venv, norm_obs=config.normalize_obs, norm_reward=config.normalize_reward, gamma=config.gamma)
    return VecFrameStack(normalized, config.frame_stack) if config.frame_stack > 1 else normalized


class ZeroInitActionHead(BaseCallback):
    """Zeroes the policy's action head (weights and bias) as training starts, so the untrained
    policy's mean action is exactly 0: for the residual agent, exactly the analytic controller.

    Named under ``callback`` in the hyperparameter file, where rl-zoo3 and ``lipm-push train``
    both find it. Only a model that has neither stepped nor been updated is zeroed, so a resumed
    run keeps its weights; the update count is checked too because rl-zoo3's ``--trained-agent``
    restarts the timestep count at 0. The head still learns (its gradient is latent x dL/da),
    unlike a zeroed hidden layer.

    ``log_std`` sets each action entry's initial log standard deviation. Under gSDE
    (``use_sde``), whose log-std is a (features, actions) matrix, it is the log std at features of
    unit root mean square: each entry of action j's column becomes ``log_std[j] - log(sqrt(F))``.
    """

    def __init__(self, log_std: Sequence[float] | None = None, verbose: int = 0):
        super().__init__(verbose)
        self.log_std = None if log_std is None else [float(v) for v in log_std]
        if self.log_std is not None and not all(math.isfinite(v) for v in self.log_std):
            raise ValueError(f"log_std must be finite numbers, got {log_std!r}")

    def _on_training_start(self) -> None:
        if self.model.num_timesteps == 0 and self.model._n_updates == 0:
            if isinstance(self.model, SAC):
                self._zero_sac_actor(self.model.policy.actor)
                return
            policy = self.model.policy
            with torch.no_grad():
                policy.action_net.weight.zero_()
                policy.action_net.bias.zero_()
                if self.log_std is not None:
                    actions = policy.log_std.shape[-1]
                    if len(self.log_std) != actions:
                        raise ValueError(f"log_std has {len(self.log_std)} entries, the action {actions}")
                    log_std = torch.tensor(self.log_std, dtype=policy.log_std.dtype)
                    if policy.log_std.dim() == 2:
                        # gSDE: action j's std is sqrt(sum_i f_i^2 exp(2 log_std[i, j])) for features f; a
                        # column at log_std[j] - log(sqrt(F)) gives exp(log_std[j]) at features of unit RMS.
                        log_std = log_std - 0.5 * math.log(policy.log_std.shape[0])
                    policy.log_std.copy_(log_std.expand_as(policy.log_std))

    def _zero_sac_actor(self, actor) -> None:
        """SAC's actor: its mean layer zeroed, so the squashed mean action tanh(0) is 0 (on a
        symmetric action box, 0 itself); with ``log_std``, its log-std layer's weights zeroed and
        its bias set to it, so every entry starts at that state-independent std (before the tanh)."""
        if actor.use_sde and self.log_std is not None:
            raise ValueError("ZeroInitActionHead's log_std for SAC under gSDE is not supported: give log_std_init")
        with torch.no_grad():
            actor.mu.weight.zero_()
            actor.mu.bias.zero_()
            if self.log_std is not None:
                actions = actor.mu.out_features
                if len(self.log_std) != actions:
                    raise ValueError(f"log_std has {len(self.log_std)} entries, the action {actions}")
                actor.log_std.weight.zero_()
                actor.log_std.bias.copy_(torch.tensor(self.log_std, dtype=actor.log_std.bias.dtype))

    def _on_step(self) -> bool:
        return True


CALLBACK_CLASSES: dict[str, type[BaseCallback]] = {ZERO_INIT_ACTION_HEAD: ZeroInitActionHead}
"""Each name of :data:`~lipm_push_env.experiments.train_config.CALLBACKS` -> the class rl-zoo3 imports by it."""


def config_callbacks(config: TrainConfig) -> list[BaseCallback]:
    """New instances of the callback classes of ``config.callback``, as rl-zoo3 makes them (with
    :attr:`~lipm_push_env.experiments.train_config.TrainConfig.action_log_std` as ZeroInitActionHead's ``log_std``)."""
    kwargs = {ZERO_INIT_ACTION_HEAD: {"log_std": config.action_log_std}} if config.action_log_std else {}
    return [CALLBACK_CLASSES[name](**kwargs.get(name, {})) for name in config.callback]


def build_model(config: TrainConfig, env: VecEnv, seed: int, tensorboard_log: Path | None) -> BaseAlgorithm:
    """A fresh model of ``config.algo`` on ``env`` (CPU) as its training starts: the config's
    callbacks have had their start-of-training call (``learn`` calls them again), so with
    :class:`ZeroInitActionHead` its mean action is exactly 0 already."""
    model = algorithm_class(config.algo)(
        config.policy,
        env,
        policy_kwargs=config.policy_kwargs(),
        tensorboard_log=None if tensorboard_log is None else str(tensorboard_log),
        seed=seed,
        device="cpu",
        **config.algo_kwargs(),
    )
    callbacks = CallbackList(config_callbacks(config))
    callbacks.init_callback(model)
    callbacks.on_training_start(locals_={}, globals_={})
    return model


class RolloutCheckpoint(CheckpointCallback):
    """SB3's CheckpointCallback, but saving model and VecNormalize statistics only between an update
    and the next rollout, once ``save_freq`` env steps have passed since the last save.

    SB3's own callback saves mid-rollout: the weights then lag the saved timestep count by the
    partial rollout, which a resume would silently skip. Here a checkpoint's weights, statistics
    and timestep count always match. ``on_save(timesteps)`` runs after every save.
    """

    def __init__(self, save_freq: int, save_path: Path, on_save: Callable[[int], None], prefix: str = CHECKPOINT_PREFIX):
        super().__init__(save_freq=save_freq, save_path=str(save_path), name_prefix=prefix, save_vecnormalize=True)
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
        if hasattr(self.model, "replay_buffer"):
            # An off-policy run resumes from its buffer too: the latest only (400k v3 transitions are ~0.1 GB).
            latest = replay_buffer_path(self.save_path, self.name_prefix, self.num_timesteps)
            stale = [path for path in latest.parent.glob(replay_buffer_path("", self.name_prefix, "*").name) if path != latest]
            self.model.save_replay_buffer(latest)
            for path in stale:
                path.unlink()
        self.last_saved = self.num_timesteps
        self.on_save(self.num_timesteps)


@dataclasses.dataclass(frozen=True)
class Checkpoint:
    """One saved checkpoint: model and VecNormalize statistics after ``timesteps`` env steps."""

    timesteps: int
    model_path: Path
    vecnormalize_path: Path


def checkpoints(checkpoint_dir: Path) -> list[Checkpoint]:
    """Every checkpoint in ``checkpoint_dir`` (of any algorithm of :data:`~lipm_push_env.experiments.train_config.ALGOS`) whose model and statistics both exist, by timesteps."""
    pattern = re.compile(rf"(?P<prefix>{'|'.join(checkpoint_prefix(algo) for algo in ALGOS)})_(?P<steps>\d+)_steps\.zip")
    found = []
    for path in checkpoint_dir.glob("*_steps.zip"):
        match = pattern.fullmatch(path.name)
        if match is None:
            continue
        stats = checkpoint_dir / f"{match['prefix']}_vecnormalize_{match['steps']}_steps.pkl"
        if stats.is_file():
            found.append(Checkpoint(int(match["steps"]), path, stats))
    return sorted(found, key=lambda c: c.timesteps)


def latest_checkpoint(checkpoint_dir: Path) -> Checkpoint | None:
    """The checkpoint with the most timesteps whose model and statistics both exist, or None."""
    found = checkpoints(checkpoint_dir)
    return found[-1] if found else None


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
        "cpu": cpu_model(),
        "cpu_count": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "python": platform.python_version(),
        **{name: version(name) for name in ("numpy", "torch", "stable-baselines3", "gymnasium", "mujoco")},
    }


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
    stored, current = TrainConfig.from_json(record["config"]).as_json(), config.as_json()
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
    command: str | None = None,
    callbacks: Sequence[BaseCallback] = (),
    wrapper: Callable[[gym.Env], gym.Env] | None = None,
) -> TrainResult:
    """Train ``config.algo`` on ``config.env_id`` and write the artefacts of the module docstring to ``out_dir``.

    ``resume``: continue the run in ``out_dir`` from its latest checkpoint (model, VecNormalize
    statistics, timestep count and TensorBoard curve) up to ``config.n_timesteps``; the config may
    differ only in :data:`RESUME_MAY_CHANGE`, and the envs and torch are reseeded from
    (seed, timesteps) so the continued run meets new episodes. Without ``resume``, ``out_dir``
    must not hold a run already. ``quick``: use :meth:`~lipm_push_env.experiments.train_config.TrainConfig.quick`. ``progress``: SB3's
    progress bar. ``command``: what ``run.json`` records as the command (default: this process's
    own, which for a spawned worker is not the one typed). ``callbacks``: SB3 callbacks run after
    the config's and before the checkpoint saver (a diagnosis or an experiment's own; the config
    does not record them, so a resumed run needs them given again; each segment of ``run.json``
    lists their class names). ``wrapper``: each training env's wrapper (:func:`build_vec_env`),
    recorded by its qualified name as ``run.json``'s ``env_wrapper`` (a resume must give the same
    one); the model sees the wrapped observations, so it plays only on envs wrapped alike.
    Sets torch to :data:`TORCH_THREADS` thread(s) for the process.
    """
    started = time.perf_counter()
    if quick:
        config = config.quick()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    out = Path(out_dir)
    run_path, checkpoint_dir, tensorboard_dir = out / RUN_FILE, out / CHECKPOINT_DIR, out / TENSORBOARD_DIR
    wrapped = wrapper_name(wrapper)
    if resume:
        record, checkpoint = _previous_run(run_path, checkpoint_dir, config, seed)
        if record.get("env_wrapper") != wrapped:
            raise ValueError(f"the run in {out} was trained with the env wrapper {record.get('env_wrapper')}, not {wrapped}: resume it with its own")
        segment_seed = _resume_seed(seed, checkpoint.timesteps)
    else:
        if run_path.exists() or latest_checkpoint(checkpoint_dir) is not None:
            raise ValueError(f"{out} already holds a run: resume it or train into another directory")
        checkpoint, segment_seed = None, seed
        record = {
            "env_id": config.env_id,
            **({} if wrapped is None else {"env_wrapper": wrapped}),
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
        "command": command or shlex.join(sys.orig_argv),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": machine_info(),
        "quick": quick,
        "seed_used": segment_seed,
        "resumed_from": None if checkpoint is None else str(checkpoint.model_path.relative_to(out)),
        "start_timesteps": 0 if checkpoint is None else checkpoint.timesteps,
        "target_timesteps": config.n_timesteps,
        "extra_callbacks": [type(c).__name__ for c in callbacks],
    }
    record.update(config=config.as_json(), finished=False)
    record["segments"].append(segment)

    def log_progress(timesteps: int) -> None:
        segment.update(end_timesteps=timesteps, wall_time_s=round(time.perf_counter() - started, 3))
        record.update(total_timesteps=timesteps, wall_time_s=round(sum(s["wall_time_s"] for s in record["segments"]), 3))
        _write_json(run_path, record)

    set_random_seed(segment_seed)
    env = build_vec_env(config, segment_seed, None if checkpoint is None else checkpoint.vecnormalize_path, wrapper)
    prefix = checkpoint_prefix(config.algo)
    try:
        if checkpoint is None:
            model = build_model(config, env, segment_seed, tensorboard_dir)
        else:
            model = algorithm_class(config.algo).load(checkpoint.model_path, env=env, device="cpu", tensorboard_log=str(tensorboard_dir))
            model.set_random_seed(segment_seed)
            if hasattr(model, "replay_buffer"):
                buffer = replay_buffer_path(checkpoint_dir, prefix, checkpoint.timesteps)
                segment["replay_buffer_restored"] = buffer.is_file()  # False: the run goes on from an empty buffer
                if buffer.is_file():
                    model.load_replay_buffer(buffer)
        log_progress(model.num_timesteps)
        saver = RolloutCheckpoint(config.checkpoint_freq, checkpoint_dir, log_progress, prefix)
        model.learn(
            config.n_timesteps - model.num_timesteps,
            callback=[*config_callbacks(config), *callbacks, saver],
            reset_num_timesteps=checkpoint is None,
            tb_log_name=config.algo.upper(),
            progress_bar=progress,
        )
        model.save(out / MODEL_FILE)
        model.get_vec_normalize_env().save(str(out / VECNORMALIZE_FILE))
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

    model: BaseAlgorithm
    normalizer: VecNormalize | None
    """Unattached to any env; used only for ``normalize_obs`` with the saved statistics. None: the
    model was saved without statistics and sees raw observations."""
    frame_stack: int = 1
    """Observations the model sees at once (its run's :attr:`~lipm_push_env.experiments.train_config.TrainConfig.frame_stack`)."""

    @property
    def observation_space(self) -> gym.Space:
        return self.model.observation_space

    @property
    def action_space(self) -> gym.Space:
        return self.model.action_space

    def _normalized(self, obs: Any) -> np.ndarray:
        obs = np.asarray(obs, dtype=self.observation_space.dtype)
        return obs if self.normalizer is None else self.normalizer.normalize_obs(obs)

    def predict(self, obs: Any) -> np.ndarray:
        """The deterministic action for one observation, or one action per row of a batch.

        The observation is cast to the observation space's dtype and normalised exactly as the
        training VecNormalize did; the action is clipped to the action space like SB3's predict.
        A model that stacks observations (:attr:`frame_stack` > 1) acts from its history: play an
        episode with :meth:`actor`.
        """
        if self.frame_stack > 1:
            raise ValueError(f"this model acts on its last {self.frame_stack} observations: play each episode with Policy.actor()")
        action, _ = self.model.predict(self._normalized(obs), deterministic=True)
        return action

    def actor(self) -> Callable[[Any], np.ndarray]:
        """The deterministic policy for one episode, called with each of its observations in turn
        (the first is the reset's): :meth:`predict`, or with :attr:`frame_stack` > 1 the model on
        the last ``frame_stack`` normalised observations, stacked as VecFrameStack stacked them in
        training (zeros before the episode's first)."""
        if self.frame_stack == 1:
            return self.predict
        frame_space = gym.spaces.Box(
            low=-np.inf, high=np.inf, shape=(self.observation_space.shape[0] // self.frame_stack,), dtype=self.observation_space.dtype
        )
        stack = StackedObservations(1, self.frame_stack, frame_space)
        started = False

        def act(obs: Any) -> np.ndarray:
            nonlocal started
            frame = self._normalized(obs)[None]
            if started:
                stacked, _ = stack.update(frame, np.zeros(1, dtype=bool), [{}])
            else:
                stacked, started = stack.reset(frame), True
            action, _ = self.model.predict(stacked[0], deterministic=True)
            return action

        return act


def _size(space: gym.Space) -> Any:
    return space.shape[0] if len(space.shape) == 1 else space.shape


def stacked_space(space: gym.Space, frame_stack: int) -> gym.Space:
    """The observation space a model sees whose run stacked ``frame_stack`` of ``space``'s (as VecFrameStack builds it)."""
    return space if frame_stack == 1 else StackedObservations(1, frame_stack, space).stacked_observation_space


def check_spaces(model: BaseAlgorithm, env: gym.Env, frame_stack: int = 1) -> None:
    """A ValueError in one line unless ``env``'s observation and action spaces are the model's
    (``frame_stack`` of the env's observations for a model that stacks them), e.g.
    "the model expects 31 observations, LipmPush-v1 gives 27"."""
    name = env.spec.id if env.spec is not None else type(env.unwrapped).__name__
    stacked = f" ({frame_stack} stacked)" if frame_stack > 1 else ""
    for what, ours, theirs, phrase in (
        ("observation", model.observation_space, stacked_space(env.observation_space, frame_stack), "expects {} observations, {} gives {}" + stacked),
        ("action", model.action_space, env.action_space, "gives {} actions, {} takes {}"),
    ):
        if ours.shape != theirs.shape:
            raise ValueError("the model " + phrase.format(_size(ours), name, _size(theirs)))
        if ours != theirs:
            raise ValueError(f"the model's {what} space is not {name}'s: {what}s of the same size, other bounds or dtype")


def load_policy(
    model_dir: str | os.PathLike[str] | ModelSource, env: gym.Env | None = None, algo: str | None = None
) -> Policy:
    """The policy at ``model_dir``, any model :func:`~lipm_push_env.experiments.models.find_model`
    reads (a ``lipm-push train`` folder, an rl-zoo3 run, a .zip), loaded with ``algo`` (default:
    the recorded or implied one), statistics frozen.

    With ``env``, its observation and action spaces must match the model's (ValueError otherwise).
    """
    source = model_dir if isinstance(model_dir, ModelSource) else find_model(model_dir, algo)
    model = algorithm_class(source.algo).load(source.model_path, device="cpu")
    normalizer = None
    if source.vecnormalize_path is not None:
        with source.vecnormalize_path.open("rb") as stream:
            normalizer = pickle.load(stream)
        if not isinstance(normalizer, VecNormalize):
            raise ValueError(f"{source.vecnormalize_path} holds a {type(normalizer).__name__}, not VecNormalize statistics")
        normalizer.training = False
        normalizer.norm_reward = False
    if env is not None:
        check_spaces(model, env, source.frame_stack)
    return Policy(model=model, normalizer=normalizer, frame_stack=source.frame_stack)


def throughput_fps(config: TrainConfig, rollouts: int = 2, seed: int = 0) -> float:
    """Env steps per wall second of training (collection and updates) over ``rollouts`` rollouts
    (SAC: of 1024 env steps each, once its updates have begun).

    One rollout and update run first, untimed, so process start-up and first-call costs are excluded.
    """
    torch.set_num_threads(TORCH_THREADS)
    env = build_vec_env(config, seed)
    try:
        model = build_model(config, env, seed, tensorboard_log=None)
        rollout = config.n_steps * config.n_envs if config.algo == "ppo" else max(1024, config.learning_starts)
        model.learn(rollout)
        started = time.perf_counter()
        model.learn(rollouts * rollout, reset_num_timesteps=False)
        return rollouts * rollout / (time.perf_counter() - started)
    finally:
        env.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``lipm-push train`` and ``train/train.py``."""
    parser.add_argument("--env-id", help=f"Gymnasium env id, an entry of the config (default {DEFAULT_ENV_ID})")
    parser.add_argument("--algo", choices=ALGOS, help="the algorithm (default ppo; with --resume: the run's)")
    parser.add_argument("--config", type=Path, help="hyperparameter YAML (default: the package's hyperparams/<algo>.yaml)")
    parser.add_argument("--out", type=Path, required=True, help="output directory of the run, e.g. runs/NAME")
    parser.add_argument("--seed", type=int, help="seed of torch, numpy and the envs (default 0; with --resume: the run's)")
    parser.add_argument("--timesteps", type=int, help="override n_timesteps (with --resume: the new total)")
    parser.add_argument("--n-envs", type=int, help="override n_envs")
    parser.add_argument("--vec-env", choices=tuple(VEC_ENVS), help="vector env (default dummy)")
    parser.add_argument(
        "--checkpoint-freq", type=int, help=f"env steps between checkpoints (default {TrainConfig.checkpoint_freq})"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue the run in --out from its latest checkpoint, with the config it recorded"
    )
    parser.add_argument(
        "--quick", action="store_true", help=f"a tiny run for tests: PPO {QUICK_SETTINGS}, SAC {QUICK_SAC_SETTINGS} (no --timesteps)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Train as the arguments say; print where the artefacts are. Bad input: message and exit code 2."""
    overrides = {
        "n_timesteps": args.timesteps,
        "n_envs": args.n_envs,
        "vec_env": args.vec_env,
        "checkpoint_freq": args.checkpoint_freq,
    }
    try:
        if args.resume:
            if args.quick:
                raise ValueError("--resume continues with the config the run recorded: drop --quick")
            config, seed = recorded_run(args.out, **overrides)
            seed = seed if args.seed is None else args.seed
            if args.env_id not in (None, config.env_id):
                raise ValueError(f"the run in {args.out} trains {config.env_id}, not {args.env_id}")
            if args.algo not in (None, config.algo):
                raise ValueError(f"the run in {args.out} trains with {config.algo}, not {args.algo}")
        else:
            if args.quick and args.timesteps is not None:
                raise ValueError("--quick sets its own timesteps: drop --timesteps")
            algo = args.algo or "ppo"
            config = load_config(args.config or DEFAULT_CONFIG_PATHS[algo], args.env_id or DEFAULT_ENV_ID, algo, **overrides)
            seed = 0 if args.seed is None else args.seed
        result = train(config, args.out, seed, resume=args.resume, quick=args.quick, progress=not args.no_progress)
    except ValueError as error:
        print(f"lipm-push train: error: {error}", file=sys.stderr)
        return 2
    print(f"{result.total_timesteps} timesteps in {result.wall_time_s:.1f} s; model, statistics and run record in {result.out_dir}")
    return 0
