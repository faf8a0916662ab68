"""The evaluation's episode function for ``LipmPush-v0`` and ``-v1``: one policy, one scenario, one seed.

:func:`run_episode` follows the contract of :mod:`lipm_push_env.experiments.evaluation`::

    run_episode(policy_name, scenario, seed, record_trajectory) -> EpisodeResult

with the policies of :data:`POLICIES`:

============  =========================================================================================
``analytic``  the paper's controller: the zero action (the residual is exactly ``Residual()``)
``no_arm``    the same with ``PushParams(use_arm_force=False)``: the arm stays compliant after
              contact and only the walking trajectory changes to stop
``constant``  one action played in every step of every episode: the best constant of a search
              on training seeds (:mod:`lipm_push_env.experiments.constant`; the one shipped for the env
              id, or ``constants["constant"]``)
``tuned``     the analytic controller with its thresholds and gains tuned on training seeds, and a
              constant residual (v2; :mod:`lipm_push_env.experiments.baselines`)
``identify``  online identification of the obstacle from the push's response, deciding the give
              way by rule (v2; :mod:`lipm_push_env.experiments.baselines`)
``oracle``    told the obstacle and what it demands: the best training constant of its class (v2;
              privileged)
``residual``  a policy trained by :mod:`lipm_push_env.experiments.training` (``model.zip`` and
              ``vecnormalize.pkl``; observation statistics frozen), or any stable-baselines3 model
              :func:`~lipm_push_env.experiments.models.find_model` reads
``direct``    the same for a policy trained with ``action_mode="direct"`` (its own model directory)
``teacher``   a privileged teacher (:mod:`~lipm_push_env.experiments.distill`): a residual trained on the
              observation and what the robot cannot sense, read from the env each step (v3)
``student``   a trained policy as ``residual`` is, under its own name (the teacher's distilled student)
============  =========================================================================================

and any name of the ``constants`` mapping (name -> action), which plays that action, or of the
``kind_constants`` mapping (name -> {obstacle kind -> action}), which plays the action of the
scenario's obstacle kind: a *privileged* policy, told what the robot cannot sense, for the
oracle baselines of :mod:`lipm_push_env.experiments.oracle`. A name in ``from_contact`` plays the zero
action until an observation shows the contact (its ``contact`` entry), and its action from that
observation on: what a policy that reacts to the contact can do, where a constant played from
the start already holds at the contact update. Which
environment: ``env_id`` (``LipmPush-v0`` by default) with ``env_kwargs``, the keyword arguments of
``gymnasium.make`` for every policy, so all of them meet the same environment (``direct`` adds
``action_mode="direct"``); a trained policy must have been trained on the same (its
``run.json`` records it), or the call raises ValueError.

Where a trained policy's model directory comes from, first match wins:

1. the ``model_dirs`` argument (policy name -> directory), or ``model_dir`` for ``residual``:
   ``functools.partial(run_episode, model_dir="runs/ppo")`` is what the eval command hands to
   :func:`~lipm_push_env.experiments.evaluation.run_evaluation` (a partial of a module-level function
   pickles into the spawned workers);
2. for ``residual``, the environment variable :data:`MODEL_DIR_ENV` (``LIPM_PUSH_MODEL_DIR``),
   which spawned workers inherit.

Each process keeps one environment per (env id, arm, action mode, kwargs) and one loaded model per
directory: a reset restores everything an episode depends on, so results do not depend on which
episodes a worker ran before.
"""

from __future__ import annotations

import functools
import json
import math
import os
from collections.abc import Callable, Collection, Mapping, Sequence
from importlib.resources import files
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from lipm_push_env.core.params import PushParams, params_from
from lipm_push_env.envs.env import ENV_ID, ENV_ID_V1, ENV_ID_V2, ENV_ID_V3, LipmPushEnv
from lipm_push_env.envs.observations import OBSERVATIONS
from lipm_push_env.envs.registration import NEWEST_ENV_ID, VERSIONS, make
from lipm_push_env.envs.scenarios import Scenario, ScenarioRanges
from lipm_push_env.sim.simulation import PeriodLog

from . import baselines, evaluation_cli
from .models import ALGORITHMS, MODEL_FILE, ModelSource, find_model, model_files
from .results import EpisodeResult

POLICIES = ("analytic", "no_arm", "constant", "tuned", "identify", "identify_excite", "oracle", "privileged", "residual", "direct",
            "teacher", "student")
LEARNED = ("residual", "direct", "student")
"""The policies that load a trained model of the env's own observation."""
GIVEN_MODELS = (*LEARNED, "teacher")
"""The policies whose model a run names; all but the residual only through ``model_dirs``
(``teacher``: a privileged teacher of :mod:`~lipm_push_env.experiments.distill`, ``student``: its
distilled student)."""
MODEL_DIR_ENV = "LIPM_PUSH_MODEL_DIR"
"""Environment variable naming the residual policy's model directory."""
MIN_MARGIN_FLOOR_M = -1.0
"""Where the reported smallest ZMP margin is floored: with no foot loaded the margin is -inf."""

_envs: dict[tuple, gym.Env] = {}
_policies: dict[str, Any] = {}


def _env(env_id: str, no_arm: bool, action_mode: str, env_kwargs: Mapping[str, Any]) -> gym.Env:
    key = (env_id, no_arm, action_mode, repr(sorted(env_kwargs.items())))
    if key not in _envs:
        kwargs = dict(env_kwargs)
        if no_arm:
            base = kwargs.get("push", gym.spec(env_id).kwargs.get("push"))
            kwargs["push"] = params_from(PushParams, base, "push").replace(use_arm_force=False)
        if action_mode != "residual":
            kwargs["action_mode"] = action_mode
        _envs[key] = make(env_id, **kwargs)
    return _envs[key]


def _model_dir(policy_name: str, model_dir, model_dirs: Mapping[str, Any] | None) -> Path | ModelSource:
    chosen = (model_dirs or {}).get(policy_name)
    if chosen is None and policy_name == "residual":
        chosen = model_dir if model_dir is not None else os.environ.get(MODEL_DIR_ENV)
    if not chosen:
        raise ValueError(
            f"the {policy_name} policy needs a model directory: pass model_dirs={{{policy_name!r}: ...}}"
            + (f" or model_dir (functools.partial(run_episode, model_dir=...)), or set {MODEL_DIR_ENV}" if policy_name == "residual" else "")
        )
    return chosen if isinstance(chosen, ModelSource) else Path(chosen)


def trained_policy(
    model_dir: str | os.PathLike[str] | ModelSource, env: gym.Env, env_id: str, env_kwargs: Mapping[str, Any]
) -> Callable[[np.ndarray], np.ndarray]:
    """The trained policy at ``model_dir`` (its deterministic action; any model
    :func:`~lipm_push_env.experiments.models.find_model` reads, or what it found), checked against
    the env it is evaluated on: the env id and kwargs its run recorded, where it recorded them, must
    be ``env_id`` and ``env_kwargs``, except the reward's weights
    (:data:`~lipm_push_env.envs.rewards.REWARD_KWARGS`), which change neither what the policy sees
    nor what counts as success; its spaces must be the env's."""
    from lipm_push_env.envs.rewards import REWARD_KWARGS

    from .training import check_spaces, load_policy

    def task_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
        return {name: value for name, value in json.loads(json.dumps(dict(kwargs))).items() if name not in REWARD_KWARGS}

    source = model_dir if isinstance(model_dir, ModelSource) else find_model(model_dir)
    if source.env_wrapper is not None:
        raise ValueError(f"{source.model_path} was trained on {source.env_id} wrapped in {source.env_wrapper}: it plays only "
                         f"so wrapped (a privileged teacher: the 'teacher' policy, model_dirs={{'teacher': ...}})")
    trained_kwargs = source.env_kwargs if source.env_kwargs is not None else env_kwargs
    if source.env_id is not None and (source.env_id != env_id or task_kwargs(trained_kwargs) != task_kwargs(env_kwargs)):
        raise ValueError(
            f"{source.model_path} was trained on {source.env_id} with env_kwargs {trained_kwargs}, "
            f"not on {env_id} with {dict(env_kwargs)}"
        )
    key = str(source.model_path.resolve())
    if key not in _policies:
        _policies[key] = load_policy(source)
    check_spaces(_policies[key].model, env, source.frame_stack)  # every time: a process keeps a loaded model for every env it meets
    return _policies[key].actor()


def _zero_action(env: gym.Env) -> Callable[[np.ndarray], np.ndarray]:
    return baselines.constant_policy(np.zeros(env.action_space.shape, dtype=np.float32), env.action_space.shape[0])


_CONTACT_ENTRY = [entry.name for entry in OBSERVATIONS].index("contact")
"""Index of the ``contact`` entry in every observation set (v0's entries come first in v1's)."""


def from_contact_policy(policy: Callable[[np.ndarray], np.ndarray], size: int = 2) -> Callable[[np.ndarray], np.ndarray]:
    """``policy`` from the first observation that shows the contact on; the zero action (of
    ``size`` entries) before it."""
    zero = np.zeros(size, dtype=np.float32)
    return lambda obs: policy(obs) if obs[_CONTACT_ENTRY] > 0.5 else zero


def _policy(policy_name, env, env_id, env_kwargs, model_dir, model_dirs, constants, kind_constants, scenario) -> Callable[[np.ndarray], np.ndarray]:
    size = env.action_space.shape[0]
    if constants and policy_name in constants:
        return baselines.constant_policy(constants[policy_name], size)
    if kind_constants and policy_name in kind_constants:
        by_kind = kind_constants[policy_name]
        if scenario.obstacle_kind not in by_kind:
            raise ValueError(f"kind_constants[{policy_name!r}] has no action for obstacle kind {scenario.obstacle_kind!r} (has {sorted(by_kind)})")
        return baselines.constant_policy(by_kind[scenario.obstacle_kind], size)
    if policy_name in ("constant", "tuned"):
        return baselines.constant_policy(baselines.shipped(policy_name, env_id)["action"], size)
    if policy_name == "oracle":
        return baselines.oracle_policy(env, env_id)
    if policy_name == "identify":
        return baselines.identify_policy(env)
    if policy_name == "identify_excite":
        return baselines.identify_excite_policy(env)
    if policy_name == "privileged":
        return baselines.privileged_policy(env)
    if policy_name == "teacher":
        from .distill import teacher_policy

        return teacher_policy(_model_dir(policy_name, model_dir, model_dirs), env)
    if policy_name in LEARNED:
        learned_kwargs = {**env_kwargs, "action_mode": "direct"} if policy_name == "direct" else env_kwargs
        return trained_policy(_model_dir(policy_name, model_dir, model_dirs), env, env_id, learned_kwargs)
    return _zero_action(env)


def run_episode(
    policy_name: str,
    scenario: Scenario,
    seed: int,
    record_trajectory: bool,
    model_dir: str | os.PathLike[str] | ModelSource | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    env_id: str = ENV_ID,
    model_dirs: Mapping[str, str | os.PathLike[str] | ModelSource] | None = None,
    constants: Mapping[str, Sequence[float]] | None = None,
    reset_options: Mapping[str, Any] | None = None,
    kind_constants: Mapping[str, Mapping[str, Sequence[float]]] | None = None,
    from_contact: Collection[str] = (),
) -> EpisodeResult:
    """One episode of ``policy_name`` on ``scenario``, the env reset with ``seed``; see the module docstring.

    ``reset_options`` are added to the scenario's options (e.g. a pinned perturbation of
    :mod:`lipm_push_env.sim.randomize`, as the robustness sweeps do); they may not name a scenario key.
    """
    if policy_name not in POLICIES and not any(policy_name in (named or {}) for named in (constants, kind_constants)):
        raise ValueError(f"policy_name must be one of {POLICIES} or a name of constants or kind_constants, got {policy_name!r}")
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    if env_id not in VERSIONS:
        raise ValueError(f"env_id must be one of {tuple(VERSIONS)}, got {env_id!r}")
    env_kwargs = dict(env_kwargs or {})
    played_kwargs = baselines.tuned_env_kwargs(env_id, env_kwargs) if policy_name == "tuned" else env_kwargs
    env = _env(env_id, policy_name == "no_arm", "direct" if policy_name == "direct" else "residual", played_kwargs)
    act = _policy(policy_name, env, env_id, env_kwargs, model_dir, model_dirs, constants, kind_constants, scenario)
    if policy_name in from_contact:
        act = from_contact_policy(act, env.action_space.shape[0])
    unwrapped: LipmPushEnv = env.unwrapped
    unwrapped.record_periods = True
    options = scenario.as_options()
    clash = sorted(set(reset_options or {}) & set(options))
    if clash:
        raise ValueError(f"reset_options may not pin scenario keys {clash}: they belong to the scenario")
    obs, info = env.reset(seed=seed, options={**options, **(reset_options or {})})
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
        demand=info["demand"],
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

    The periods are recorded in a :class:`~lipm_push_env.sim.simulation.PeriodLog` under the
    measurement's names; the stored series (:data:`~lipm_push_env.experiments.evaluation.TRAJECTORY_SERIES`)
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

SHIPPED_POLICIES = {
    ENV_ID: "policies/residual", ENV_ID_V1: "policies/residual-v1", ENV_ID_V2: "policies/residual-v2", ENV_ID_V3: "policies/residual-v3",
}
"""The trained residual policy shipped inside the package for each env id (model.zip,
vecnormalize.pkl, run.json), each with its README: how it was made and what it does."""
DEFAULT_EPISODES = {ENV_ID: 300, ENV_ID_V1: 400, ENV_ID_V2: 400, ENV_ID_V3: 400}
"""Scenarios of the default evaluation set per env id (100 per obstacle kind, 50 of v3's eight);
each policy runs every one."""


def shipped_policy_dir(env_id: str = ENV_ID) -> str:
    """Directory of the residual policy shipped with the package for ``env_id``."""
    return str(files("lipm_push_env") / SHIPPED_POLICIES[env_id])


def is_shipped_policy(env_id: str) -> bool:
    """Whether a residual policy's model is shipped for ``env_id`` (its entry of :data:`SHIPPED_POLICIES` and the files)."""
    return env_id in SHIPPED_POLICIES and (Path(shipped_policy_dir(env_id)) / MODEL_FILE).is_file()


def shipped_constant(env_id: str) -> dict[str, Any]:
    """The shipped result of ``env_id``'s constant-action search (its ``action`` is the best constant)."""
    return baselines.shipped("constant", env_id)


def env_scenario_ranges(env_id: str) -> ScenarioRanges:
    """The scenario ranges ``env_id`` draws from (its registration's ``scenario_ranges``)."""
    return params_from(ScenarioRanges, gym.spec(env_id).kwargs.get("scenario_ranges"), "scenario_ranges")


def default_policies(env_id: str, model_given: bool = False) -> list[str]:
    """What ``lipm-push eval`` compares by default: the baselines and every shipped policy of the env
    id. v0, v1: analytic, the residual, no_arm, the constant; v2: analytic, the residual, the fixed
    rules (constant, tuned, identify), the oracle, no_arm; v3 as v2 and the privileged rule (a
    policy whose file is not shipped is left out; the residual is in wherever ``model_given``, a
    model of the user's)."""
    learned = ["residual"] if is_shipped_policy(env_id) or model_given else []
    if env_id in (ENV_ID_V2, ENV_ID_V3):
        fixed = [name for name in ("constant", "tuned") if baselines.is_shipped(name, env_id)] + ["identify"]
        fixed += ["identify_excite"] if env_id == ENV_ID_V3 else []
        told = (["oracle"] if baselines.is_shipped("oracle", env_id) else []) + (["privileged"] if env_id == ENV_ID_V3 else [])
        return ["analytic", *learned, *fixed, *told, "no_arm"]
    return ["analytic", *learned, "no_arm", *(["constant"] if baselines.is_shipped("constant", env_id) else [])]


def add_arguments(parser) -> None:
    """The evaluation options (:func:`lipm_push_env.experiments.evaluation_cli.add_arguments`), the env and the model."""
    evaluation_cli.add_arguments(parser, policy_choices=[p for p in POLICIES if p == "residual" or p not in GIVEN_MODELS], run_time_defaults={
        "episodes": ", ".join(f"{n} on {env_id}" for env_id, n in DEFAULT_EPISODES.items()),
        "policies": "the env id's baselines and shipped policies, and the residual wherever --model-dir gives one",
    })
    parser.add_argument(
        "--env-id", default=None, choices=tuple(VERSIONS),
        help=f"the environment (default: the one the model's run recorded, else the newest, {NEWEST_ENV_ID})",
    )
    parser.add_argument(
        "--model-dir", default=None, metavar="PATH",
        help="the residual policy: a lipm-push train folder, an rl-zoo3 run folder, a stable-baselines3 .zip, "
        "or a folder with one (default: the policy shipped with the package for the env id)",
    )
    parser.add_argument(
        "--algo", default=None, choices=ALGORITHMS,
        help="the algorithm that saved --model-dir (default: the one its run recorded, else the one its .zip implies)",
    )
    parser.add_argument(
        "--vecnormalize", default=None, metavar="FILE",
        help="the VecNormalize statistics of --model-dir (default: those saved beside it, if any)",
    )
    parser.add_argument(
        "--constant", type=Path, default=None, metavar="FILE",
        help="a constant.json or tune.json whose action the constant policy plays (default: the one shipped for the env id)",
    )
    add_env_kwarg_argument(parser)


def add_env_kwarg_argument(parser) -> None:
    """``--env-kwarg NAME=VALUE`` (repeatable): :func:`checked_env_kwargs` reads it."""
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="NAME=VALUE",
        help="an env kwarg for every policy's env (repeatable), e.g. --env-kwarg time_limit_steps=50; "
        "the episodes are then not the env id's own evaluation",
    )


def parse_value(text: str) -> Any:
    """An option's value: an int, else a float, a JSON object or list where it starts with ``{``
    or ``[`` (e.g. a parameter group, ``push={"tare": true}``), else the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    if text[:1] in "{[":
        try:
            return json.loads(text)
        except json.JSONDecodeError as error:
            raise ValueError(f"{text!r} is not valid JSON: {error}") from error
    return text


def env_kwargs_of(options: Sequence[str]) -> tuple[tuple[str, Any], ...]:
    """``NAME=VALUE`` options as (name, value) pairs, values as :func:`parse_value` reads them (``--env-kwarg`` of
    ``lipm-push eval``, ``audit`` and ``study``)."""
    pairs = []
    for option in options:
        name, sep, value = option.partition("=")
        if not sep or not name or not value:
            raise ValueError(f"--env-kwarg takes NAME=VALUE, got {option!r}")
        pairs.append((name, parse_value(value)))
    return tuple(pairs)


def checked_env_kwargs(env_id: str, options: Sequence[str]) -> dict[str, Any]:
    """``NAME=VALUE`` options as env kwargs (:func:`env_kwargs_of`), checked by making the env
    with them: an unknown name or a bad value is a ValueError that names it."""
    env_kwargs = dict(env_kwargs_of(options))
    _env(env_id, False, "residual", env_kwargs)  # the env's own ValueError names an unknown name, with the nearest
    return env_kwargs


def policy_identities(policies: Sequence[str], env_id: str,
                      model_dirs: Mapping[str, str | os.PathLike[str] | ModelSource] | None = None,
                      constants: Mapping[str, Sequence[float]] | None = None,
                      env_kwargs: Mapping[str, Any] | None = None) -> dict[str, str]:
    """What each policy is, for an evaluation folder's resume (:func:`~lipm_push_env.experiments.evaluation.run_evaluation`'s
    ``policy_ids``): a trained policy's model files (SHA-256 of the model and its statistics), a
    constant's action, a tuned or oracle baseline's shipped file (SHA-256), a baseline's name;
    all with the env id, and the ``env_kwargs`` where there are any."""
    import hashlib

    ids = {}
    for policy in policies:
        if constants and policy in constants:
            what = f"constant {list(map(float, constants[policy]))}"
        elif policy == "constant":
            what = f"constant {shipped_constant(env_id)['action']}"
        elif policy in GIVEN_MODELS and model_dirs and policy in model_dirs:
            given = model_dirs[policy]
            digest = hashlib.sha256()
            for path in given.files if isinstance(given, ModelSource) else model_files(given):
                digest.update(path.read_bytes())
            what = f"{policy} {digest.hexdigest()}"
        elif policy in ("tuned", "oracle") and baselines.is_shipped(policy, env_id):
            what = f"{policy} {hashlib.sha256(baselines.shipped_path(policy, env_id).read_bytes()).hexdigest()}"
        else:
            what = policy
        ids[policy] = f"{env_id} {what}" + (f" {sorted(env_kwargs.items())}" if env_kwargs else "")
    return ids


def eval_model(args) -> tuple[str, ModelSource | None]:
    """The env id and the residual's model of ``lipm-push eval``'s arguments: ``--env-id``, else the
    one ``--model-dir``'s run recorded, else the newest version; ``--model-dir``, else the policy
    shipped for the env id (None where there is none)."""
    given = find_model(args.model_dir, args.algo, args.vecnormalize) if args.model_dir else None
    if given is None and (args.algo or args.vecnormalize):
        raise ValueError("--algo and --vecnormalize describe --model-dir: give it too")
    env_id = args.env_id or (given.env_id if given is not None and given.env_id else NEWEST_ENV_ID)
    if env_id not in VERSIONS:
        raise ValueError(f"{given.record_path} records the env {env_id}, not a LipmPush version ({', '.join(VERSIONS)})")
    if given is None and is_shipped_policy(env_id):
        given = find_model(shipped_policy_dir(env_id))
    return env_id, given


def run(args) -> int:
    """``lipm-push eval``: the baselines and the shipped policies (or a model of the user's) on one seeded scenario set."""
    env_id, model = eval_model(args)
    args.policies = args.policies or default_policies(env_id, model_given=args.model_dir is not None)
    args.episodes = args.episodes or DEFAULT_EPISODES[env_id]
    if args.model_dir and "residual" not in args.policies:
        raise ValueError("--model-dir gives the residual policy, which --policies leaves out: add residual to --policies")
    if model is None and "residual" in args.policies:
        raise ValueError(f"no residual policy is shipped for {env_id}: pass --model-dir PATH (a trained model)")
    # The workers' own checks, once, before any episode runs: a bad kwarg or model, or a missing constant, fails here.
    env_kwargs = checked_env_kwargs(env_id, args.env_kwarg)
    if "residual" in args.policies:
        try:
            trained_policy(model, _env(env_id, False, "residual", env_kwargs), env_id, env_kwargs)
        except ValueError as error:
            unrecorded = model.env_id is None and args.env_id is None
            raise ValueError(f"{error} (nothing beside the model records its env: name it with --env-id)" if unrecorded else str(error)) from None
    constants = {}
    if "constant" in args.policies:
        action = baselines.action_file(args.constant, "--constant") if args.constant else shipped_constant(env_id)["action"]
        constants = {"constant": tuple(float(a) for a in action)}
    identities = policy_identities(args.policies, env_id, {"residual": model} if model else {}, constants, env_kwargs)
    episode_fn = functools.partial(run_episode, model_dir=model, env_id=env_id, env_kwargs=env_kwargs, constants=constants)
    return evaluation_cli.run(args, episode_fn, env_scenario_ranges(env_id), identities)
