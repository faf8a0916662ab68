"""The reward: its terms' weights and the terms of one env step (each reported in ``info``).

The reward of a step is the sum of :data:`REWARD_TERMS` (see ``Rewards`` in the env's docstring):
a terminal bonus or penalty by outcome, the ZMP margin's shaping, the action's magnitude, and the
gap of a stop. The weights (:class:`RewardParams`, the env kwargs of :data:`REWARD_KWARGS`) change
neither the dynamics nor the observation nor the outcome.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lipm_push_env.core.params import Params, bounded

from .outcomes import COLLIDED, FELL, STALLED, STOPPED, TIMEOUT


@dataclasses.dataclass(frozen=True)
class RewardParams(Params):
    """Weights of the reward terms (see ``Rewards``)."""

    success_reward: float = bounded(10.0, ge=0, doc="terminal reward of a success (stopped or pushed through)")
    collision_penalty: float = bounded(10.0, ge=0, doc="terminal penalty when a robot geom other than the hands touches the obstacle")
    fall_penalty: float = bounded(10.0, ge=0, doc="terminal penalty of a fall")
    zmp_margin_weight: float = bounded(0.02, ge=0, doc="per-step weight of the ZMP-margin shaping term")
    zmp_margin_scale_m: float = bounded(0.05, gt=0, doc="ZMP margin that earns the full shaping term [m]")
    ctrl_cost_weight: float = bounded(0.01, ge=0, doc="per-step weight of the action-magnitude penalty |a|^2")
    gap_weight: float = bounded(10.0, ge=0, doc="weight of the terminal gap term of a stop, per metre off the target gap [1/m]")
    gap_target_m: float = bounded(0.05, ge=0, doc="target distance from the front surface to the obstacle at a stop [m]")
    stall_penalty: float = bounded(0.0, ge=0, doc="terminal penalty of a stall (stopped where that is no success: a task failure, if a safe one)")
    timeout_penalty: float = bounded(
        0.0, ge=0, doc="penalty on the step that reaches the time limit with no other outcome (no success: a task failure, if a safe one)"
    )


REWARD_KWARGS = tuple(f.name for f in dataclasses.fields(RewardParams))
"""The env kwargs that weigh the reward's terms and nothing else: the dynamics, the observation and
the outcome (success, safety) do not depend on them, so a policy trained under other weights plays
the same task."""

REWARD_TERMS = (
    "reward_success", "reward_collision", "reward_fall", "reward_zmp", "reward_ctrl", "reward_gap", "reward_stall", "reward_timeout",
)
"""The reward's terms, each in ``info``; the reward is their sum."""


def reward_terms(
    outcome: str | None, success: bool, zmp_margin_m: float, action: np.ndarray, gap_m: float, weights: RewardParams
) -> dict[str, float]:
    """Each term of :data:`REWARD_TERMS` for one step (see ``Rewards`` in :class:`~lipm_push_env.envs.env.LipmPushEnv`)."""
    margin = zmp_margin_m if math.isfinite(zmp_margin_m) else -math.inf
    shaped = min(max(margin / weights.zmp_margin_scale_m, -1.0), 1.0)
    return {
        "reward_success": weights.success_reward if success else 0.0,
        "reward_collision": -weights.collision_penalty if outcome == COLLIDED else 0.0,
        "reward_fall": -weights.fall_penalty if outcome == FELL else 0.0,
        "reward_zmp": weights.zmp_margin_weight * shaped,
        "reward_ctrl": -weights.ctrl_cost_weight * float(np.dot(action, action)),
        "reward_gap": -weights.gap_weight * abs(gap_m - weights.gap_target_m) if outcome == STOPPED else 0.0,
        "reward_stall": -weights.stall_penalty if outcome == STALLED else 0.0,
        "reward_timeout": -weights.timeout_penalty if outcome == TIMEOUT else 0.0,
    }
