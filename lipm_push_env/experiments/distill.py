"""A privileged teacher and its observation-only student, distilled by DAgger.

The *teacher* is the residual PPO of the env id's packaged entry trained on the observation plus
what the robot cannot sense (:class:`PrivilegedObservation`): the obstacle's kind, what it
demands (stop, walk on, either, yield, rest or pass) and, for a person, the reaction time after
which they move. It bounds what a learner could make of that knowledge within the same budget: a
learned privileged ceiling beside the rule-based ones (the class oracle, the demand-told rule).

The *student* is the same policy network on the observation alone, fitted to the teacher's
deterministic action by DAgger (Ross, Gordon and Bagnell, "A reduction of imitation learning and
structured prediction to no-regret online learning", 2011): each iteration plays episodes with
the teacher's action taken with probability ``beta`` (1 at first, then ``beta_decay`` times
the last) and the student's otherwise, labels every visited state with the teacher's action,
and refits the student's actor on everything gathered so far by least squares. It starts, like
the residual, from the zeroed action head: the analytic controller. It is saved as a ``lipm-push
train`` folder (``model.zip``, ``vecnormalize.pkl``, ``run.json``) so ``lipm-push eval
--model-dir`` and every tool that reads a model play it like any trained residual; its
observation statistics are the teacher's, for the entries it sees.

The student can only learn what the observation carries: where the teacher's choice depends on
the privileged entries and nothing observed tells them apart, it learns their average.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.vec_env import VecNormalize

from lipm_push_env.core.params import Params, bounded
from lipm_push_env.envs.outcomes import REQUIREMENTS
from lipm_push_env.envs.scenarios import SCENARIO_KINDS

from .models import MODEL_FILE, RUN_FILE, VECNORMALIZE_FILES, ModelSource, find_model
from .train_config import TrainConfig

DEMAND_ORDER = REQUIREMENTS
"""The demands, in the order of the privileged observation's one-hot entries."""
PERSON = "person"
DISTILL_SEED_BASE = 500_000
"""First reset seed of the distillation's episodes (its seed s plays from ``DISTILL_SEED_BASE + 10_000 s``):
clear of the training runs' own, the validation set's (900000) and the evaluation set's (1000000)."""


def privileged_features(unwrapped) -> np.ndarray:
    """What the robot cannot sense, of the episode ``unwrapped`` (a reset LipmPushEnv) plays: the
    obstacle kind one-hot (:data:`~lipm_push_env.envs.scenarios.SCENARIO_KINDS`' order), its
    demand one-hot (:data:`DEMAND_ORDER`), and a person's reaction time [s] (0 for other kinds)."""
    kind, demand = unwrapped.scenario.obstacle_kind, unwrapped.demand
    if kind not in SCENARIO_KINDS or demand not in DEMAND_ORDER:
        raise ValueError(f"no privileged features for obstacle kind {kind!r} with demand {demand!r}")
    reaction_s = unwrapped.obstacle_unit_params.reaction_time_s if kind == PERSON else 0.0
    return np.concatenate([
        np.eye(len(SCENARIO_KINDS), dtype=np.float32)[SCENARIO_KINDS.index(kind)],
        np.eye(len(DEMAND_ORDER), dtype=np.float32)[DEMAND_ORDER.index(demand)],
        np.array([reaction_s], dtype=np.float32),
    ])


class PrivilegedObservation(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """The env's observation followed by :func:`privileged_features` (the teacher's observation)."""

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ObservationWrapper.__init__(self, env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"PrivilegedObservation extends a flat Box observation, got {space}")
        extra = len(SCENARIO_KINDS) + len(DEMAND_ORDER)
        low = np.concatenate([space.low, np.zeros(extra + 1, dtype=space.dtype)])
        high = np.concatenate([space.high, np.ones(extra, dtype=space.dtype), [np.inf]]).astype(space.dtype)
        self.observation_space = gym.spaces.Box(low=low, high=high, dtype=space.dtype)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return np.concatenate([observation, privileged_features(self.env.unwrapped)]).astype(self.observation_space.dtype)


@functools.lru_cache(maxsize=8)
def _loaded(model_path: str, vecnormalize_path: str | None, algo: str):
    from .training import load_policy

    source = ModelSource(model_path=Path(model_path), vecnormalize_path=None if vecnormalize_path is None else Path(vecnormalize_path), algo=algo)
    return load_policy(source)


def _policy_at(source: ModelSource):
    """The model of ``source`` with its frozen statistics, loaded once per process (its files' paths as the key)."""
    return _loaded(str(source.model_path), None if source.vecnormalize_path is None else str(source.vecnormalize_path), source.algo)


def teacher_policy(model_dir: str | os.PathLike[str] | ModelSource, env: gym.Env) -> Callable[[np.ndarray], np.ndarray]:
    """The teacher at ``model_dir`` playing ``env`` (unwrapped observations): each step its
    deterministic action on the observation with :func:`privileged_features` read from the env,
    as :class:`PrivilegedObservation` gave them in training. A model of other spaces, or trained on
    another env id, is a ValueError."""
    source = model_dir if isinstance(model_dir, ModelSource) else find_model(model_dir)
    if source.env_id is not None and env.spec is not None and source.env_id != env.spec.id:
        raise ValueError(f"the teacher {source.model_path} was trained on {source.env_id}, not {env.spec.id}")
    policy = _policy_at(source)
    wanted = PrivilegedObservation(env).observation_space.shape
    if policy.observation_space.shape != wanted or policy.action_space.shape != env.action_space.shape:
        raise ValueError(
            f"the teacher {source.model_path} sees {policy.observation_space.shape} and acts {policy.action_space.shape}; "
            f"{env.spec.id if env.spec else 'the env'} with the privileged entries gives {wanted} and takes {env.action_space.shape}"
        )
    unwrapped = env.unwrapped
    return lambda obs: policy.predict(np.concatenate([obs, privileged_features(unwrapped)]))


@dataclasses.dataclass(frozen=True)
class DistillConfig(Params):
    """DAgger's settings (see the module docstring)."""

    iterations: int = bounded(8, ge=1, doc="rounds of play, label and refit")
    episodes_per_iteration: int = bounded(100, ge=1, doc="episodes each round plays")
    beta_decay: float = bounded(0.5, ge=0, le=1, doc="the teacher's share of the actions after each round, times the last (the first round's is 1)")
    epochs: int = bounded(30, ge=1, doc="passes over the gathered states at each refit")
    batch_size: int = bounded(256, ge=1, doc="states per gradient step")
    learning_rate: float = bounded(1e-3, gt=0, doc="Adam's step size of the refit")


def _actor_mean(policy, obs: torch.Tensor) -> torch.Tensor:
    """An SB3 ActorCriticPolicy's mean action (before any clipping) on normalised observations."""
    latent = policy.mlp_extractor.forward_actor(policy.extract_features(obs, policy.pi_features_extractor))
    return policy.action_net(latent)


def distill(teacher_dir: str | os.PathLike[str], out_dir: str | os.PathLike[str], seed: int = 0,
            config: DistillConfig = DistillConfig(), progress: bool = True) -> dict[str, Any]:
    """DAgger from the teacher at ``teacher_dir`` (a ``lipm-push train`` folder trained with
    :class:`PrivilegedObservation`) into a student written to ``out_dir``; returns its record
    (also ``out_dir/run.json``): each round's teacher share, episodes' success, states and fit."""
    from .training import TORCH_THREADS, build_model, build_vec_env, wrapper_name

    teacher_dir, out = Path(teacher_dir), Path(out_dir)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if (out / MODEL_FILE).exists():
        raise ValueError(f"{out} already holds a model: distil into another directory")
    run_file = teacher_dir / RUN_FILE
    if not run_file.is_file():
        raise ValueError(f"the teacher {teacher_dir} has no {RUN_FILE}: give a lipm-push train folder")
    record = json.loads(run_file.read_text(encoding="utf-8"))
    wrapper = wrapper_name(PrivilegedObservation)
    if record.get("env_wrapper") != wrapper:
        raise ValueError(f"the teacher {teacher_dir} was not trained with {wrapper} (its run records {record.get('env_wrapper')})")
    train_config = dataclasses.replace(TrainConfig.from_json(record["config"]), n_envs=1, vec_env="dummy")
    source = find_model(teacher_dir)
    torch.set_num_threads(TORCH_THREADS)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    started = time.perf_counter()

    # The student: the teacher's network shape on the plain observation, its head zeroed (the analytic controller).
    venv = build_vec_env(train_config, seed)
    try:
        env = venv.venv.envs[0]
        teach = teacher_policy(source, env)  # refuses a teacher of other spaces before any episode
        normalizer = _policy_at(source).normalizer
        n = venv.observation_space.shape[0]
        statistics = None
        if normalizer is not None:
            statistics = VecNormalize(venv.venv, norm_obs=normalizer.norm_obs, norm_reward=False, training=False,
                                      clip_obs=normalizer.clip_obs, epsilon=normalizer.epsilon)
            statistics.obs_rms.mean = normalizer.obs_rms.mean[:n].copy()
            statistics.obs_rms.var = normalizer.obs_rms.var[:n].copy()
            statistics.obs_rms.count = normalizer.obs_rms.count
        student = build_model(train_config, venv, seed, None)
        policy = student.policy
        parameters = [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]
        optimiser = torch.optim.Adam(parameters, lr=config.learning_rate)
        low, high = venv.action_space.low, venv.action_space.high

        states: list[np.ndarray] = []
        labels: list[np.ndarray] = []
        rounds = []
        episode = 0
        for iteration in range(config.iterations):
            beta = config.beta_decay ** iteration
            successes = 0
            for _ in range(config.episodes_per_iteration):
                obs, _ = env.reset(seed=DISTILL_SEED_BASE + 10_000 * seed + episode)
                episode += 1
                done = False
                while not done:
                    teacher_action = teach(obs)
                    seen = obs.astype(np.float32) if statistics is None else statistics.normalize_obs(obs.astype(np.float32))
                    states.append(seen)
                    labels.append(teacher_action)
                    if rng.random() < beta:
                        action = teacher_action
                    else:
                        with torch.no_grad():
                            action = np.clip(_actor_mean(policy, torch.as_tensor(seen[None])).numpy()[0], low, high)
                    obs, _, terminated, truncated, info = env.step(action)
                    done = terminated or truncated
                successes += bool(info["is_success"])
            x, y = torch.as_tensor(np.array(states)), torch.as_tensor(np.array(labels))
            for _ in range(config.epochs):
                order = torch.randperm(len(x))
                for start in range(0, len(x), config.batch_size):
                    batch = order[start:start + config.batch_size]
                    loss = torch.mean((_actor_mean(policy, x[batch]) - y[batch]) ** 2)
                    optimiser.zero_grad()
                    loss.backward()
                    optimiser.step()
            with torch.no_grad():
                fit = float(torch.mean((_actor_mean(policy, x) - y) ** 2))
            rounds.append({"iteration": iteration, "beta": beta, "episodes": config.episodes_per_iteration,
                           "success": successes / config.episodes_per_iteration, "states": len(x), "mse": fit})
            if progress:
                print(f"round {iteration}: beta {beta:.3f}, success {successes / config.episodes_per_iteration:.2f}, {len(x)} states, mse {fit:.4f}", flush=True)
    finally:
        venv.close()

    out.mkdir(parents=True, exist_ok=True)
    student.save(out / MODEL_FILE)
    if statistics is not None:
        statistics.save(str(out / VECNORMALIZE_FILES[0]))
    result = {
        "env_id": train_config.env_id,
        "seed": seed,
        "config": train_config.as_json(),
        "total_timesteps": 0,
        "finished": True,
        "distilled_from": str(teacher_dir),
        "distill": dataclasses.asdict(config),
        "rounds": rounds,
        "wall_time_s": round(time.perf_counter() - started, 3),
    }
    (out / RUN_FILE).write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return result
