"""The PPO run's configuration: :class:`TrainConfig` and the YAML file it is read from.

The hyperparameters ship inside the package, ``lipm_push_env/hyperparams/ppo.yaml``
(:data:`DEFAULT_CONFIG_PATH`, one entry per Gymnasium env id, rl-baselines3-zoo style; its
comments list the keys). :func:`load_config` reads an entry into a validated :class:`TrainConfig`,
with the command line's overrides; an unknown key or a bad value is a ValueError naming it and
the file. :mod:`lipm_push_env.training` runs the config.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Callable
from importlib.resources import files
from pathlib import Path
from typing import Any

import torch
import yaml
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from lipm_push_env.params import Params, bounded

DEFAULT_CONFIG_PATH = Path(str(files("lipm_push_env") / "hyperparams" / "ppo.yaml"))
"""The hyperparameters shipped inside the package."""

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
PPO_ARGS = (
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
    *PPO_ARGS,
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
        raise ValueError(f"config file {path} does not exist")
    with path.open(encoding="utf-8") as stream:
        document = yaml.safe_load(stream)
    if not isinstance(document, dict) or env_id not in document:
        known = ", ".join(map(str, document)) if isinstance(document, dict) else "none"
        raise ValueError(f"{path} has no entry for env id {env_id!r} (entries: {known})")
    where = f"{path} [{env_id}]"
    fields = config_fields(document[env_id], where)
    fields.update(given(overrides))
    try:
        return TrainConfig(env_id=env_id, **fields)
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from error


def given(overrides: dict[str, Any]) -> dict[str, Any]:
    """The overrides that were given: a None value means not given."""
    return {key: value for key, value in overrides.items() if value is not None}
