"""Synthetic episode results for the tests of the evaluation's runner, result type and statistics."""

from __future__ import annotations

import zlib

import numpy as np

from lipm_push_env.experiments.results import EpisodeResult
from lipm_push_env.envs.scenarios import Scenario


def synthetic_episode(policy: str, scenario: Scenario, seed: int, record_trajectory: bool) -> EpisodeResult:
    """A deterministic stand-in for the environment: success is a coin whose bias the scenario sets."""
    rng = np.random.default_rng([seed, zlib.crc32(policy.encode())])
    late = scenario.contact_phase > (0.8 if policy == "residual" else 0.6)
    success = bool(rng.uniform() < (0.2 if late else 0.9))
    t = np.linspace(0.0, 2.0, 21)
    return EpisodeResult.for_episode(
        policy,
        scenario,
        seed,
        outcome="stopped" if success else "collided",
        is_success=success,
        episode_return=float(rng.normal()),
        episode_steps=np.int64(400),
        sim_time_s=np.float32(2.0),
        final_gap_m=0.1 if success else -0.01,
        max_push_force_n=15.0 * rng.uniform(),
        min_zmp_margin_m=0.02,
        trajectory={"t_s": t, "base_x_m": 0.1 * t, "contact_time_s": 1.0} if record_trajectory else None,
    )


def plain_result(policy="analytic", success=True, **scenario):
    return EpisodeResult.for_episode(
        policy, Scenario(**scenario), 1, outcome="stopped" if success else "fell", is_success=success,
        episode_return=0.0, episode_steps=1, sim_time_s=0.1, final_gap_m=0.0, max_push_force_n=0.0, min_zmp_margin_m=0.0,
    )
