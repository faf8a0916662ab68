"""A training run's configuration: :class:`TrainConfig` and the YAML file it is read from.

The hyperparameters ship inside the package, one file per algorithm (:data:`ALGOS`):
``lipm_push_env/hyperparams/ppo.yaml`` (:data:`DEFAULT_CONFIG_PATH`) and ``sac.yaml``
(:data:`DEFAULT_CONFIG_PATHS`), one entry per Gymnasium env id, in rl-baselines3-zoo's syntax, so
``python -m rl_zoo3.train --algo <algo> --env <id> --gym-packages lipm_push_env -conf <file>`` trains
from it as is; their comments list the keys). :func:`load_config` reads an entry into a validated
:class:`TrainConfig`, with the command line's overrides; an unknown key or a bad value is a
ValueError naming it and the file. Where rl-zoo3 ``eval``s a string (``policy_kwargs``,
``normalize``), :func:`zoo_value` parses it instead, allowing literals, ``dict(...)`` and a few
names only. :mod:`lipm_push_env.experiments.training` runs the config.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import math
import os
import re
from collections.abc import Callable, Mapping
from importlib.resources import files
from pathlib import Path
from typing import Any

import torch
import yaml
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from lipm_push_env.core.params import Params, bounded

ALGOS = ("ppo", "sac")
"""The algorithms a run trains with: stable-baselines3's PPO (on-policy) and SAC (off-policy)."""
DEFAULT_CONFIG_PATHS = {algo: Path(str(files("lipm_push_env") / "hyperparams" / f"{algo}.yaml")) for algo in ALGOS}
"""Each algorithm's hyperparameters shipped inside the package."""
DEFAULT_CONFIG_PATH = DEFAULT_CONFIG_PATHS["ppo"]

VEC_ENVS: dict[str, type[DummyVecEnv] | type[SubprocVecEnv]] = {"dummy": DummyVecEnv, "subproc": SubprocVecEnv}
POLICIES = ("MlpPolicy", "MultiInputPolicy")
ACTIVATIONS: dict[str, type[torch.nn.Module]] = {
    "nn.Tanh": torch.nn.Tanh,
    "nn.ReLU": torch.nn.ReLU,
    "nn.ELU": torch.nn.ELU,
    "nn.LeakyReLU": torch.nn.LeakyReLU,
}
"""The activation functions a ``policy_kwargs`` string may name, under the names rl-zoo3 evaluates
them by (its ``exp_manager`` imports ``torch.nn as nn``)."""

ZERO_INIT_ACTION_HEAD = "lipm_push_env.experiments.training.ZeroInitActionHead"
CALLBACKS = (ZERO_INIT_ACTION_HEAD,)
"""The callback classes a file may name under ``callback`` (rl-zoo3 imports and instantiates them
by these names; :func:`lipm_push_env.experiments.training.config_callbacks` does the same for these only)."""

QUICK_SETTINGS: dict[str, int] = {
    "n_timesteps": 384,
    "n_envs": 2,
    "n_steps": 64,
    "batch_size": 64,
    "n_epochs": 2,
    "checkpoint_freq": 128,
}
"""What ``--quick`` changes for PPO: three rollouts of 2 x 64 steps and a checkpoint after each update."""
QUICK_SAC_SETTINGS: dict[str, int] = {
    "n_timesteps": 384,
    "n_envs": 2,
    "batch_size": 64,
    "buffer_size": 1000,
    "learning_starts": 64,
    "checkpoint_freq": 128,
}
"""What ``--quick`` changes for SAC: 384 steps, updates from the 64th, a checkpoint every 128."""

# Each kind of field annotation -> (test of a value, what the error says the value must be).
_KINDS: dict[str, tuple[Callable[[Any], bool], str]] = {
    "int": (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "str": (lambda v: isinstance(v, str), "a string"),
    "tuple[int, ...]": (
        lambda v: isinstance(v, tuple) and all(isinstance(i, int) and not isinstance(i, bool) for i in v),
        "a list of integers",
    ),
    "tuple[str, ...]": (lambda v: isinstance(v, tuple) and all(isinstance(i, str) for i in v), "a list of names"),
    "tuple[float, ...]": (
        lambda v: isinstance(v, tuple) and all(isinstance(i, (int, float)) and not isinstance(i, bool) and math.isfinite(i) for i in v),
        "a list of finite numbers",
    ),
    "dict[str, Any]": (lambda v: isinstance(v, dict) and all(isinstance(k, str) for k in v), "a mapping with string keys"),
}

# Choice fields -> their allowed values (for a tuple field: of each of its items).
_CHOICES: dict[str, tuple[str, ...]] = {
    "vec_env": tuple(VEC_ENVS),
    "policy": POLICIES,
    "activation_fn": tuple(ACTIVATIONS),
    "callback": CALLBACKS,
    "algo": ALGOS,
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
    "use_sde",
    "sde_sample_freq",
)
# TrainConfig fields passed to SAC() under the same name.
SAC_ARGS = (
    "learning_rate",
    "buffer_size",
    "learning_starts",
    "batch_size",
    "tau",
    "gamma",
    "train_freq",
    "gradient_steps",
    "ent_coef",
    "use_sde",
    "sde_sample_freq",
)
ALGO_ARGS = {"ppo": PPO_ARGS, "sac": SAC_ARGS}
SAC_DEFAULTS: dict[str, Any] = {"batch_size": 256, "ent_coef": "auto", "log_std_init": -3.0, "net_arch_pi": (256, 256), "net_arch_vf": (256, 256)}
"""stable-baselines3's SAC defaults where they are not its PPO's (:class:`TrainConfig`'s): what an
entry of a SAC file leaves out takes these, as rl-zoo3 leaves it to SAC()."""
_ENT_COEF_AUTO = re.compile(r"auto(_(?P<init>[0-9.eE+-]+))?")

# How run.json files recorded the config before the file took rl-zoo3's syntax.
_OLD_ACTIVATION_NAMES = {"tanh": "nn.Tanh", "relu": "nn.ReLU", "elu": "nn.ELU", "leaky_relu": "nn.LeakyReLU"}
# The callback's name before the package's modules moved into layer subpackages (runs and studies
# recorded it so; the shipped policies' run.json among them).
_OLD_CALLBACK_NAMES = {"lipm_push_env.training.ZeroInitActionHead": ZERO_INIT_ACTION_HEAD}


@dataclasses.dataclass(frozen=True)
class TrainConfig(Params):
    """Everything a training run depends on except its seed. Defaults are stable-baselines3's PPO
    defaults (:func:`load_config` starts a SAC entry from :data:`SAC_DEFAULTS`); a field one
    algorithm does not have is left at its default by the other's files."""

    env_id: str
    """Gymnasium env id, e.g. "LipmPush-v0" or "Pendulum-v1"."""
    algo: str = "ppo"
    """The algorithm, a name of :data:`ALGOS`: which file's entry it is (rl-zoo3's ``--algo``), not a key of the file."""
    n_envs: int = bounded(1, ge=1, doc="environments stepped in parallel")
    vec_env: str = "dummy"
    """"dummy" (all envs in this process) or "subproc" (one process each); the command line's
    ``--vec-env`` (as in rl-zoo3), not a key of the file."""
    n_timesteps: int = bounded(1_000_000, ge=1, doc="env steps to train for; PPO rounds up to whole rollouts")
    checkpoint_freq: int = bounded(
        50_000, ge=1, doc="env steps between checkpoints; the command line's --checkpoint-freq, not a key of the file"
    )
    callback: tuple[str, ...] = ()
    """Callback classes that run beside training, from :data:`CALLBACKS` (the file's ``callback``);
    :data:`ZERO_INIT_ACTION_HEAD` makes the untrained policy's mean action exactly 0."""
    action_log_std: tuple[float, ...] = ()
    """Initial log standard deviation of each action entry, which :data:`ZERO_INIT_ACTION_HEAD` sets
    on a fresh model in place of ``log_std_init``'s one value for all (the file's
    ``callback: [{lipm_push_env.experiments.training.ZeroInitActionHead: {log_std: [...]}}]``, rl-zoo3's form for
    a callback's keyword arguments); empty: ``log_std_init`` for every entry. With :attr:`use_sde`
    an entry is the log of the action's standard deviation where the policy's features have unit
    root mean square (each entry of the action's column of gSDE's matrix gets ``log_std -
    log(sqrt(features))``)."""
    policy: str = "MlpPolicy"
    """stable-baselines3 policy name: "MlpPolicy" or "MultiInputPolicy"."""
    learning_rate: float = bounded(3e-4, gt=0, doc="Adam step size")
    n_steps: int = bounded(2048, ge=1, doc="steps per env in one rollout")
    batch_size: int = bounded(64, ge=2, doc="minibatch size of the updates")
    n_epochs: int = bounded(10, ge=1, doc="passes over each rollout")
    gamma: float = bounded(0.99, gt=0, le=1, doc="discount factor (also VecNormalize's reward discount)")
    gae_lambda: float = bounded(0.95, ge=0, le=1, doc="GAE bias-variance trade-off")
    clip_range: float = bounded(0.2, gt=0, doc="PPO's probability-ratio clip")
    ent_coef: float | str = 0.0
    """Entropy bonus weight, >= 0; SAC's may also be "auto" (learned, from 1) or "auto_<initial value>"."""
    vf_coef: float = bounded(0.5, ge=0, doc="value-loss weight")
    max_grad_norm: float = bounded(0.5, gt=0, doc="gradient-norm clip")
    use_sde: bool = False
    """Generalized state-dependent exploration (gSDE): the exploration noise is a linear function of
    the policy's last hidden features, its matrix drawn anew every ``sde_sample_freq`` steps, in
    place of white Gaussian noise at every step. Its log-std is then a (features, actions) matrix
    (``log_std_init`` sets every entry; :attr:`action_log_std` each action's column)."""
    sde_sample_freq: int = bounded(
        -1, ge=-1, doc="env steps (per env) between draws of gSDE's noise matrix; -1: only at the start of each rollout"
    )
    buffer_size: int = bounded(1_000_000, ge=1, doc="SAC: transitions its replay buffer holds")
    learning_starts: int = bounded(100, ge=0, doc="SAC: env steps collected before its first update")
    tau: float = bounded(0.005, gt=0, le=1, doc="SAC: Polyak step of its target networks")
    train_freq: int = bounded(1, ge=1, doc="SAC: env steps (per env) between update phases")
    gradient_steps: int = bounded(1, ge=-1, doc="SAC: gradient steps per update phase; -1: as many as env steps collected")
    log_std_init: float = bounded(0.0, doc="initial log standard deviation of the Gaussian policy (log of action units)")
    net_arch_pi: tuple[int, ...] = bounded((64, 64), ge=1, doc="hidden layer widths of the policy network")
    net_arch_vf: tuple[int, ...] = bounded((64, 64), ge=1, doc="hidden layer widths of the value network (SAC: of each Q network)")
    activation_fn: str = "nn.Tanh"
    """Hidden-layer activation, a name of :data:`ACTIVATIONS`: "nn.Tanh", "nn.ReLU", "nn.ELU" or "nn.LeakyReLU"."""
    ortho_init: bool = True
    """stable-baselines3's orthogonal initialisation (action head gain 0.01); PPO's only."""
    normalize_obs: bool = False
    """VecNormalize the observations (running mean and variance)."""
    normalize_reward: bool = False
    """VecNormalize the rewards (running variance of the discounted return)."""
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    """Keyword arguments of ``gymnasium.make``."""
    frame_stack: int = bounded(
        1, ge=1,
        doc="observations the policy sees at once, the newest last (rl-zoo3's frame_stack: stable-baselines3's "
        "VecFrameStack over the normalised observations, zeros before an episode's first); 1: the current one only",
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.type in _KINDS and not _KINDS[f.type][0](value):
                raise ValueError(f"TrainConfig.{f.name} must be {_KINDS[f.type][1]}, got {value!r}")
            items = value if isinstance(value, tuple) else (value,)
            if f.name in _CHOICES and any(item not in _CHOICES[f.name] for item in items):
                raise ValueError(f"TrainConfig.{f.name} must be one of {_CHOICES[f.name]}, got {value!r}")
        self._check_ent_coef()
        if self.gradient_steps == 0:
            raise ValueError("TrainConfig.gradient_steps must be >= 1 or -1 (as many as env steps collected), got 0")
        if self.sde_sample_freq == 0:
            raise ValueError("TrainConfig.sde_sample_freq must be -1 (a draw per rollout) or >= 1, got 0")
        if self.sde_sample_freq != -1 and not self.use_sde:
            raise ValueError(f"TrainConfig.sde_sample_freq ({self.sde_sample_freq}) needs use_sde: true")
        if self.action_log_std and ZERO_INIT_ACTION_HEAD not in self.callback:
            raise ValueError(f"TrainConfig.action_log_std needs the callback {ZERO_INIT_ACTION_HEAD}, which sets it")
        if self.algo != "ppo":
            return
        rollout = self.n_steps * self.n_envs
        if rollout < 2:
            raise ValueError("TrainConfig.n_steps * n_envs must be > 1: PPO needs two samples to normalise advantages")
        if self.batch_size > rollout:
            raise ValueError(
                f"TrainConfig.batch_size ({self.batch_size}) must be <= n_steps * n_envs ({rollout}), the rollout size"
            )

    def _check_ent_coef(self) -> None:
        value = self.ent_coef
        if isinstance(value, str):
            match = _ENT_COEF_AUTO.fullmatch(value)
            try:
                initial = 1.0 if match is None or match["init"] is None else float(match["init"])
            except ValueError:
                match = None
            if self.algo != "sac" or match is None or not (math.isfinite(initial) and initial > 0):
                allowed = 'a number >= 0, or "auto" or "auto_<initial value > 0>"' if self.algo == "sac" else "a number >= 0"
                raise ValueError(f"TrainConfig.ent_coef must be {allowed} for {self.algo}, got {value!r}")
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
            raise ValueError(f"TrainConfig.ent_coef must be a number >= 0, got {value!r}")

    def quick(self) -> TrainConfig:
        """A copy small enough for tests and smoke runs (:data:`QUICK_SETTINGS`, SAC's :data:`QUICK_SAC_SETTINGS`)."""
        return self.replace(**(QUICK_SAC_SETTINGS if self.algo == "sac" else QUICK_SETTINGS))

    def algo_kwargs(self) -> dict[str, Any]:
        """The fields the algorithm's constructor takes under the same names (:data:`ALGO_ARGS`)."""
        return {name: getattr(self, name) for name in ALGO_ARGS[self.algo]}

    def policy_kwargs(self) -> dict[str, Any]:
        """The ``policy_kwargs`` of the algorithm's policy (SAC's: no ``ortho_init``, the critic's layers under ``qf``)."""
        if self.algo == "sac":
            return {
                "log_std_init": self.log_std_init,
                "net_arch": {"pi": list(self.net_arch_pi), "qf": list(self.net_arch_vf)},
                "activation_fn": ACTIVATIONS[self.activation_fn],
            }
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
        """The inverse of :meth:`as_json`; also reads the configs run.json files recorded before the
        file took rl-zoo3's syntax (``zero_init_action: true`` for the callback
        :data:`ZERO_INIT_ACTION_HEAD`, activation names such as "tanh"), as the shipped policy's does,
        and the callback's module path before the package's layers (``lipm_push_env.training``)."""
        fields = dict(fields)
        if "zero_init_action" in fields:
            fields["callback"] = (ZERO_INIT_ACTION_HEAD,) if fields.pop("zero_init_action") else ()
        if "callback" in fields:
            fields["callback"] = tuple(_OLD_CALLBACK_NAMES.get(name, name) for name in fields["callback"])
        activation = fields.get("activation_fn")
        if isinstance(activation, str) and activation in _OLD_ACTIVATION_NAMES:
            fields["activation_fn"] = _OLD_ACTIVATION_NAMES[activation]
        tuples = {f.name for f in dataclasses.fields(cls) if f.type.startswith("tuple[")}
        return cls(**{name: tuple(value) if name in tuples else value for name, value in fields.items()})


# Keys of an entry read as TrainConfig fields of the same name; policy_kwargs, normalize and
# callback are read by their own functions below.
_COMMON_KEYS = ("n_envs", "n_timesteps", "policy", "env_kwargs", "frame_stack")
_FLAT_KEYS = {algo: (*_COMMON_KEYS, *args) for algo, args in ALGO_ARGS.items()}
_ENTRY_KEYS = {algo: (*keys, "policy_kwargs", "normalize", "callback") for algo, keys in _FLAT_KEYS.items()}
_POLICY_KWARGS_KEYS = {"ppo": ("log_std_init", "net_arch", "activation_fn", "ortho_init"), "sac": ("log_std_init", "net_arch", "activation_fn")}
_CRITIC_KEY = {"ppo": "vf", "sac": "qf"}
_NORMALIZE_KEYS = {"norm_obs": "normalize_obs", "norm_reward": "normalize_reward"}
# Keys of the project's earlier files that an rl-zoo3 entry cannot hold (rl-zoo3 would pass them to
# PPO()), and where they went.
_MOVED_KEYS = {
    "vec_env": "not a key of an rl-zoo3 entry: give --vec-env on the command line, as to rl_zoo3.train",
    "checkpoint_freq": "not a key of an rl-zoo3 entry: give --checkpoint-freq on the command line (rl_zoo3.train: --save-freq)",
    "zero_init_action": f"not a key of an rl-zoo3 entry: name {ZERO_INIT_ACTION_HEAD} under callback",
}


def _dotted_name(node: ast.expr) -> str | None:
    """``"nn.Tanh"`` for the expression ``nn.Tanh``; None unless ``node`` is a chain of names."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _dotted_name(node.value)
        return None if base is None else f"{base}.{node.attr}"
    return None


def _literal(node: ast.expr, where: str, names: Mapping[str, Any]) -> Any:
    """The value of one node of a :func:`zoo_value` expression (see there for what is allowed)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, (bool, int, float, str)):
        return node.value
    if (
        isinstance(node, ast.UnaryOp)
        and isinstance(node.op, (ast.USub, ast.UAdd))
        and isinstance(node.operand, ast.Constant)
        and type(node.operand.value) in (int, float)
    ):
        return -node.operand.value if isinstance(node.op, ast.USub) else node.operand.value
    if isinstance(node, ast.List):
        return [_literal(item, where, names) for item in node.elts]
    if isinstance(node, ast.Tuple):
        return tuple(_literal(item, where, names) for item in node.elts)
    if isinstance(node, ast.Dict):
        if not all(isinstance(key, ast.Constant) and isinstance(key.value, str) for key in node.keys):
            raise ValueError(f"{where}: {ast.unparse(node)!r}: a dict's keys must be strings")
        return _dict([(key.value, value) for key, value in zip(node.keys, node.values)], where, names)
    if (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id == "dict"
        and not node.args
        and all(keyword.arg is not None for keyword in node.keywords)
    ):
        return _dict([(keyword.arg, keyword.value) for keyword in node.keywords], where, names)
    name = _dotted_name(node)
    if name is not None:
        if name not in names:
            raise ValueError(f"{where}: unknown name {name!r} (allowed names: {', '.join(names) or 'none'})")
        return names[name]
    raise ValueError(
        f"{where}: {ast.unparse(node)!r} is not allowed: only numbers, strings, True/False, lists, tuples, "
        "dicts with string keys, dict(key=value, ...) and the allowed names"
    )


def _dict(pairs: list[tuple[str, ast.expr]], where: str, names: Mapping[str, Any]) -> dict[str, Any]:
    """The dict of ``{key: value, ...}`` or ``dict(key=value, ...)``; a key given twice is an error."""
    keys = [key for key, _ in pairs]
    repeated = sorted({key for key in keys if keys.count(key) > 1})
    if repeated:
        raise ValueError(f"{where}: key(s) {repeated} given more than once")
    return {key: _literal(value, where, names) for key, value in pairs}


def zoo_value(text: str, where: str, names: Mapping[str, Any]) -> Any:
    """The value of a Python-expression string of an rl-zoo3 file, read without running it.

    rl-zoo3 ``eval``s such strings (e.g. ``policy_kwargs``); here only literals (numbers, strings,
    True/False, lists, tuples, dicts with string keys), ``dict(key=value, ...)`` and the dotted
    names of ``names`` (mapped to their values) are allowed, so a string builds data and names
    allow-listed objects but never runs code. Anything else, an unknown name or a syntax error is
    a ValueError naming ``where`` and the problem.
    """
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as error:
        raise ValueError(f"{where}: {text!r} is not a Python expression ({error.msg})") from None
    except (RecursionError, MemoryError):
        raise ValueError(f"{where}: the expression is nested too deeply to be read") from None
    return _literal(tree.body, where, names)


def _mapping(value: Any, where: str, known: tuple[str, ...], hints: Mapping[str, str] | None = None) -> dict[str, Any]:
    """``value`` as a mapping whose keys are all in ``known``; else a ValueError naming ``where``
    (and, for an unknown key of ``hints``, where that setting went)."""
    if not isinstance(value, dict):
        raise ValueError(f"{where} must be a mapping, got {value!r}")
    for key in value:
        if key not in known:
            hint = (hints or {}).get(key, f"known keys: {', '.join(known)}")
            raise ValueError(f"{where}: unknown key {key!r} ({hint})")
    return value


def _net_arch(value: Any, where: str, critic: str = "vf") -> dict[str, tuple[int, ...]]:
    """A ``net_arch``, a list shared by both networks or ``dict(pi=[...], vf=[...])`` (SAC: ``qf``
    for ``critic``), as config fields."""
    if isinstance(value, list):
        return {"net_arch_pi": tuple(value), "net_arch_vf": tuple(value)}
    arch = _mapping(value, where, ("pi", critic))
    for key in ("pi", critic):
        if not isinstance(arch.get(key), list):
            raise ValueError(f"{where}.{key} must be a list of layer widths, got {arch.get(key)!r}")
    return {"net_arch_pi": tuple(arch["pi"]), "net_arch_vf": tuple(arch[critic])}


def _policy_kwargs(value: Any, where: str, algo: str = "ppo") -> dict[str, Any]:
    """The config fields of ``policy_kwargs``: rl-zoo3's string such as
    ``"dict(log_std_init=-2.0, net_arch=[64, 64], activation_fn=nn.Tanh)"``, or a mapping."""
    kwargs = _mapping(zoo_value(value, where, ACTIVATIONS) if isinstance(value, str) else value, where, _POLICY_KWARGS_KEYS[algo])
    fields = {key: kwargs[key] for key in ("log_std_init", "ortho_init") if key in kwargs}
    if "net_arch" in kwargs:
        fields.update(_net_arch(kwargs["net_arch"], f"{where}.net_arch", _CRITIC_KEY[algo]))
    if "activation_fn" in kwargs:
        names = {cls: name for name, cls in ACTIVATIONS.items()}
        activation = kwargs["activation_fn"]
        if not isinstance(activation, type) or activation not in names:
            raise ValueError(f"{where}.activation_fn must be one of the names {', '.join(ACTIVATIONS)}, got {activation!r}")
        fields["activation_fn"] = names[activation]
    return fields


def _normalize(value: Any, where: str) -> dict[str, bool]:
    """The config fields of ``normalize``: true or false (both or neither of observations and
    rewards), or the keyword arguments of VecNormalize as rl-zoo3's string such as
    ``"dict(norm_obs=True, norm_reward=False)"`` or a mapping."""
    if isinstance(value, bool):
        return {field: value for field in _NORMALIZE_KEYS.values()}
    if not isinstance(value, (str, dict)):
        raise ValueError(f"{where} must be true, false, a mapping or a string such as \"dict(norm_obs=True)\", got {value!r}")
    kwargs = _mapping(zoo_value(value, where, {}) if isinstance(value, str) else value, where, tuple(_NORMALIZE_KEYS))
    # rl-zoo3 passes these to VecNormalize, which normalises both unless told otherwise.
    return {field: kwargs.get(key, True) for key, field in _NORMALIZE_KEYS.items()}


def config_fields(entry: Any, where: str, algo: str = "ppo") -> dict[str, Any]:
    """The :class:`TrainConfig` fields of one YAML entry of ``algo``'s file; unknown keys (another
    algorithm's among them) raise a ValueError naming ``where``."""
    other = {key: f"a setting of {name.upper()}, not of {algo.upper()}" for name, keys in _FLAT_KEYS.items() for key in keys if key not in _FLAT_KEYS[algo]}
    entry = _mapping(entry, where, _ENTRY_KEYS[algo], hints={**_MOVED_KEYS, **other})
    fields = {key: entry[key] for key in _FLAT_KEYS[algo] if key in entry}
    if "policy_kwargs" in entry:
        fields.update(_policy_kwargs(entry["policy_kwargs"], f"{where}.policy_kwargs", algo))
    if "normalize" in entry:
        fields.update(_normalize(entry["normalize"], f"{where}.normalize"))
    if "callback" in entry:
        fields.update(_callbacks(entry["callback"], f"{where}.callback"))
    return fields


def _callbacks(value: Any, where: str) -> dict[str, Any]:
    """rl-zoo3's ``callback``: a class name, or a list of names and one-key {name: keyword arguments}
    mappings. TrainConfig checks the names; the one keyword argument taken is
    :data:`ZERO_INIT_ACTION_HEAD`'s ``log_std`` (:attr:`TrainConfig.action_log_std`)."""
    names, fields = [], {}
    for item in value if isinstance(value, list) else [value]:
        if isinstance(item, dict):
            if len(item) != 1:
                raise ValueError(f"{where}: a callback with keyword arguments is one {{name: {{keyword: value}}}} mapping, got {item!r}")
            (name, kwargs), = item.items()
            if name != ZERO_INIT_ACTION_HEAD or not isinstance(kwargs, dict) or set(kwargs) - {"log_std"}:
                raise ValueError(f"{where}: only {ZERO_INIT_ACTION_HEAD} takes a keyword argument, log_std; got {item!r}")
            if "log_std" in kwargs:
                log_std = kwargs["log_std"]
                fields["action_log_std"] = tuple(log_std) if isinstance(log_std, list) else log_std
            item = name
        names.append(item)
    fields["callback"] = tuple(names)
    return fields


def load_config(path: str | os.PathLike[str], env_id: str, algo: str = "ppo", **overrides: Any) -> TrainConfig:
    """The config of ``env_id`` in ``algo``'s YAML file at ``path``, with ``overrides`` (None values ignored).

    Raises ValueError for an unknown algorithm, a missing file, an env id the file lacks, an unknown
    key (naming the key and the file) or an invalid value (naming the field and the file).
    """
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {', '.join(ALGOS)}, got {algo!r}")
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"config file {path} does not exist")
    with path.open(encoding="utf-8") as stream:
        document = yaml.safe_load(stream)
    if not isinstance(document, dict) or env_id not in document:
        known = ", ".join(map(str, document)) if isinstance(document, dict) else "none"
        raise ValueError(f"{path} has no entry for env id {env_id!r} (entries: {known})")
    where = f"{path} [{env_id}]"
    fields = {**(SAC_DEFAULTS if algo == "sac" else {}), **config_fields(document[env_id], where, algo)}
    fields.update(given(overrides))
    try:
        return TrainConfig(env_id=env_id, algo=algo, **fields)
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from error


def given(overrides: dict[str, Any]) -> dict[str, Any]:
    """The overrides that were given: a None value means not given."""
    return {key: value for key, value in overrides.items() if value is not None}
