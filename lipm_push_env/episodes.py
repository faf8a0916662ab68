"""The evaluation's episode function for ``LipmPush-v0``: one policy, one scenario, one seed.

:func:`run_episode` follows the contract of :mod:`lipm_push_env.evaluation`::

    run_episode(policy_name, scenario, seed, record_trajectory) -> EpisodeResult

with the policies of :data:`POLICIES`:

``analytic``  the paper's controller: the zero action (the residual is exactly ``Residual()``)
``no_arm``    the same with ``PushParams(use_arm_force=False)``: the arm stays compliant after
              contact and only the walking trajectory changes to stop
``residual``  a PPO policy trained by :mod:`lipm_push_env.training`, from a model directory
              (``model.zip`` and ``vecnormalize.pkl``; observation statistics frozen)

Where the residual policy's model directory comes from, first match wins:

1. the ``model_dir`` argument: ``functools.partial(run_episode, model_dir="runs/ppo")`` is what
   the eval command hands to :func:`~lipm_push_env.evaluation.run_evaluation` (a partial of a
   module-level function pickles into the spawned workers);
2. the environment variable :data:`MODEL_DIR_ENV` (``LIPM_PUSH_MODEL_DIR``), which spawned
   workers inherit.

``env_kwargs`` (the same partial) are the keyword arguments of ``gymnasium.make`` for every policy,
so all of them meet the same environment; the residual policy must have been trained with the same
ones (its ``run.json`` records them), or the call raises ValueError. Each process keeps one
environment per policy kind and one loaded model per directory: a reset restores everything an
episode depends on, so results do not depend on which episodes a worker ran before.
"""

from __future__ import annotations

import functools
import json
import math
import os
from collections.abc import Callable, Mapping
from importlib.resources import files
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from . import evaluation_cli
from .env import ENV_ID, LipmPushEnv
from .params import PushParams, params_from
from .results import EpisodeResult
from .scenarios import Scenario
from .simulation import PeriodLog

POLICIES = ("analytic", "no_arm", "residual")
MODEL_DIR_ENV = "LIPM_PUSH_MODEL_DIR"
"""Environment variable naming the residual policy's model directory."""
MIN_MARGIN_FLOOR_M = -1.0
"""Where the reported smallest ZMP margin is floored: with no foot loaded the margin is -inf."""

_envs: dict[tuple[bool, str], gym.Env] = {}
_policies: dict[str, Any] = {}


def _env(no_arm: bool, env_kwargs: Mapping[str, Any]) -> gym.Env:
    key = (no_arm, repr(sorted(env_kwargs.items())))
    if key not in _envs:
        kwargs = dict(env_kwargs)
        if no_arm:
            kwargs["push"] = params_from(PushParams, kwargs.get("push"), "push").replace(use_arm_force=False)
        _envs[key] = gym.make(ENV_ID, **kwargs)
    return _envs[key]


def _model_dir(model_dir: str | os.PathLike[str] | None) -> Path:
    chosen = model_dir if model_dir is not None else os.environ.get(MODEL_DIR_ENV)
    if not chosen:
        raise ValueError(
            f"the residual policy needs a model directory: pass model_dir (functools.partial(run_episode, model_dir=...)) "
            f"or set {MODEL_DIR_ENV}"
        )
    return Path(chosen)


def _residual_policy(model_dir: Path, env: gym.Env, env_kwargs: Mapping[str, Any]) -> Callable[[np.ndarray], np.ndarray]:
    """The trained policy in ``model_dir``, checked against the env it is evaluated on."""
    from .training import RUN_FILE, load_policy

    key = str(model_dir.resolve())
    if key not in _policies:
        run_file = model_dir / RUN_FILE
        if run_file.is_file():
            trained = json.loads(run_file.read_text(encoding="utf-8"))["config"]
            if trained["env_id"] != ENV_ID or trained["env_kwargs"] != json.loads(json.dumps(dict(env_kwargs))):
                raise ValueError(
                    f"{model_dir} was trained on {trained['env_id']} with env_kwargs {trained['env_kwargs']}, "
                    f"not on {ENV_ID} with {dict(env_kwargs)}"
                )
        _policies[key] = load_policy(model_dir, env)
    return _policies[key].predict


def _zero_action(obs: np.ndarray) -> np.ndarray:
    return np.zeros(2, dtype=np.float32)


def run_episode(
    policy_name: str,
    scenario: Scenario,
    seed: int,
    record_trajectory: bool,
    model_dir: str | os.PathLike[str] | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
) -> EpisodeResult:
    """One episode of ``policy_name`` on ``scenario``, the env reset with ``seed``; see the module docstring."""
    if policy_name not in POLICIES:
        raise ValueError(f"policy_name must be one of {POLICIES}, got {policy_name!r}")
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    env_kwargs = dict(env_kwargs or {})
    env = _env(policy_name == "no_arm", env_kwargs)
    act = _residual_policy(_model_dir(model_dir), env, env_kwargs) if policy_name == "residual" else _zero_action
    unwrapped: LipmPushEnv = env.unwrapped
    unwrapped.record_periods = True
    obs, info = env.reset(seed=seed, options=scenario.as_options())
    episode_return, steps, margin = 0.0, 0, math.inf
    periods = []
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(act(obs))
        episode_return += float(reward)
        steps += 1
        margin = min(margin, info["zmp_margin_m"])
        periods += unwrapped.periods
        done = terminated or truncated
    unwrapped.record_periods = False
    push_true = [m.push_force_true_n for m, _, _ in periods]
    return EpisodeResult.for_episode(
        policy_name,
        scenario,
        seed,
        outcome=info["outcome"],
        is_success=info["is_success"],
        episode_return=episode_return,
        episode_steps=steps,
        sim_time_s=info["time_s"],
        final_gap_m=info["gap_m"],
        max_push_force_n=max([0.0, *push_true]),
        min_zmp_margin_m=max(margin, MIN_MARGIN_FLOOR_M),
        trajectory=_trajectory(periods, unwrapped) if record_trajectory else None,
    )


def _trajectory(periods: list, env: LipmPushEnv) -> dict[str, np.ndarray]:
    """The evaluation's trajectory series (one sample per control period) and constants.

    The periods are recorded in a :class:`~lipm_push_env.simulation.PeriodLog` under the
    measurement's names; the stored series (:data:`~lipm_push_env.evaluation.TRAJECTORY_SERIES`)
    take them as they are where the quantity is the same, and derive the others: the time since
    the episode's start, the COG in the stance ankle's frame and the support's two ends.
    """
    log = PeriodLog(status_fields=("stance_x_m",))
    for measurement, status, base_x in periods:
        log.append(measurement, status, base_x_m=base_x, orbital_energy=env.energies(measurement, status)[0])
    series = log.arrays()
    kept = ("base_x_m", "obstacle_x_m", "push_force_est_n", "push_force_true_n", "hand_x_base_m", "hand_z_base_m", "zmp_x_m")
    trajectory = {
        "t_s": series["time_s"] - env.start_time_s,
        "cog_x_m": series["com_x_m"] - series["stance_x_m"],
        "cog_v_m_s": series["com_vx_m_s"],
        **{key: series[key] for key in kept},
        "support_min_m": series["support_m"][:, 0],
        "support_max_m": series["support_m"][:, 1],
        "orbital_energy": series["orbital_energy"],
        "cog_height_m": np.array(env.gait.cog_height_m),
        "robot_mass_kg": np.array(env.simulation.biped.robot_mass_kg),
    }
    final = periods[-1][1]
    if final.contact and final.stop_plan is not None:
        trajectory["contact_time_s"] = np.array(final.contact_time_s - env.start_time_s)
        trajectory["arm_stiffness_n_m"] = np.array(final.stop_plan.k_n_m)
        trajectory["contact_cog_x_m"] = np.array(final.stop_plan.x_c_m)
    return trajectory


# -- the ``lipm-push eval`` command -------------------------------------------------------------

SHIPPED_POLICY = "policies/residual"
"""The trained residual policy shipped inside the package (model.zip, vecnormalize.pkl, run.json)."""
DEFAULT_EPISODES = 300
"""Scenarios of the default evaluation set; each policy runs every one."""


def shipped_policy_dir() -> str:
    """Directory of the residual policy shipped with the package."""
    return str(files("lipm_push_env") / SHIPPED_POLICY)


def add_arguments(parser) -> None:
    """The evaluation options (:func:`lipm_push_env.evaluation_cli.add_arguments`) and the model."""
    evaluation_cli.add_arguments(parser)
    parser.set_defaults(episodes=DEFAULT_EPISODES)
    parser.add_argument(
        "--model-dir", default=None,
        help="the residual policy's model directory (default: the policy shipped with the package)",
    )


def run(args) -> int:
    """``lipm-push eval``: analytic, residual and no-arm policies on one seeded scenario set."""
    model_dir = args.model_dir or shipped_policy_dir()
    if "residual" in args.policies:
        # The workers' own check, once, before any episode runs: a bad model fails here, clearly.
        try:
            _residual_policy(Path(model_dir), _env(False, {}), {})
        except ValueError as error:
            raise SystemExit(f"lipm-push eval: {error} (train one with 'lipm-push train')") from error
    return evaluation_cli.run(args, functools.partial(run_episode, model_dir=model_dir))
